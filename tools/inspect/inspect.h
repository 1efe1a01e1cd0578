// What `vxp inspect` shows and checks: a summary of a package, a full verification of every checksum
// and cross-reference, and the extraction of a section into a standard file format.
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "vxp/formats/package_reader.h"

namespace vxp {

// Header, sections (kind, level, sizes, codec, ratio), per level (voxels, pages, bytes per voxel of
// each section), bounds, transform and stage parameters. Reads only the metadata section's bytes.
nlohmann::json inspect_package(const PackageReader& reader);
// The same summary as aligned text for a terminal.
std::string format_inspection(const nlohmann::json& summary);

// Verifies that the padding between sections is zero (the only bytes no checksum covers), every section's
// checksum and decoding, then the cross-references: point cells inside their
// level and in Morton order, page coordinates inside the level, every lookup id below the point count
// and pointing at a point in that cell, page point ranges matching the points. Throws vxp::Error
// (bad_input) naming the first problem. Returns the number of checks made.
std::uint64_t verify_package(const PackageReader& reader);

// Writes `what` to `output` in the source mesh's coordinates: "metadata" (JSON), "proxy" (OBJ or PLY by
// the output's extension), "points:LEVEL" (PLY: voxel centres with normal and colour).
// Throws vxp::Error: usage for an unknown `what` or extension, bad_input if the section is missing.
void extract_section(const PackageReader& reader, const std::string& what, const std::filesystem::path& output);

}  // namespace vxp
