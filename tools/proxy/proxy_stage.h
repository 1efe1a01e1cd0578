// The simplify-proxy stage as library calls: every level's enclosing proxy (level_proxies.h) into the package's
// level_proxy_mesh sections, one per level, plus the whole-object proxy_mesh (a copy of the proxy of
// ProxyOptions::proxy_level, clamped to the finest level: the one proxy that a 2.0 reader, which skips the
// per-level sections, uses, as before). SPEC.md, "proxy_mesh".
//
// The stage records what it did under metadata "stages"."simplify-proxy" (level_proxies_record): per level the
// method, triangles, the exact check's counts, the decimation (target met or not) or tightening, and
// with measure_gap the gap. Nothing falls back silently.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include <nlohmann/json.hpp>

#include "enclosing_proxy.h"
#include "level_proxies.h"
#include "vxp/formats/package_reader.h"
#include "vxp/formats/package_writer.h"

namespace vxp {

// Rewrites `package` with its proxy sections replaced, from the cells of its finest lod_points level (the
// coarser levels' cells are their parents). Returns {"stage", "sections": {label: stored bytes}, "levels": [...]}
// with each level's method, triangles, seconds and (measure_gap) gap. Throws vxp::Error (bad_input) for a
// package without lod_points.
nlohmann::json run_simplify_proxy(const std::filesystem::path& package, const ProxyOptions& options);

// The occupied cells of lod_points[level] (ascending Morton codes), decoded from the section's occupancy code
// alone, without its attributes. Throws vxp::Error (bad_input) when the section is missing or does not decode.
std::vector<std::uint64_t> read_level_cells(const PackageReader& reader, std::uint32_t level);

// Every level's proxy from the finest level's cells (ascending Morton codes; each coarser level's cells are the
// parents of the next finer level's). Throws vxp::Error (bad_input) for an object without voxels.
std::vector<LevelProxy> build_proxies_from_finest(std::vector<std::uint64_t> finest_codes, std::uint32_t finest_level,
                                                  const ProxyOptions& options);
// Adds the level_proxy_mesh sections of `proxies` and the whole object's proxy_mesh (a copy of the proxy of
// options.proxy_level, clamped to the finest level) to `writer`.
void add_proxy_sections(PackageWriter& writer, const std::vector<LevelProxy>& proxies, const ProxyOptions& options);

// build-svo's in-memory path: builds every level's proxy from `level_codes` (level l's cells, ascending Morton codes, l
// = 0 .. finest) and adds the proxy sections to `writer`. Returns the stage's record for metadata "stages".
nlohmann::json write_proxy_sections(PackageWriter& writer, std::span<const std::span<const std::uint64_t>> level_codes,
                                    const ProxyOptions& options);

}  // namespace vxp
