// How a stage changes a package (SPEC.md, "Writing"): a new package that keeps every section the stage does not
// own byte for byte, adds the stage's own, and records the stage in the metadata; and what the stage reports of
// it, taken from the table of contents the writer returns rather than from reading the package back.
#pragma once

#include <filesystem>
#include <functional>
#include <vector>

#include <nlohmann/json.hpp>

#include "vxp/formats/metadata.h"
#include "vxp/formats/package_reader.h"
#include "vxp/formats/package_writer.h"

namespace vxp {

// Rewrites `package` (or creates it) with `metadata` merged into what the package already records (stages it
// does not name are kept), every section not of a `replaced` kind kept byte for byte, and the sections `write`
// adds. Throws vxp::Error (bad_input) when the package was made from another voxel grid (level, origin or
// voxel size differ). Returns the table of contents written.
std::vector<SectionInfo> update_package(const std::filesystem::path& package, Metadata metadata,
                                        const std::vector<pkg::SectionKind>& replaced,
                                        const std::function<void(PackageWriter&)>& write);

// {label: stored bytes} of the sections of `kinds` in a table of contents.
nlohmann::json section_sizes(const std::vector<SectionInfo>& toc, const std::vector<pkg::SectionKind>& kinds);

// The same read back from the package (for a stage that has not moved to the returned TOC yet).
nlohmann::json sections_of(const std::filesystem::path& package, const std::vector<pkg::SectionKind>& kinds);

}  // namespace vxp
