// The bake-lookup stage over a package: the lod_points of every level in, page_directory, lookup_pages and
// coarse_occupancy of every level out (lookup_builder.h), every other section kept byte for byte.
#pragma once

#include <filesystem>

#include <nlohmann/json.hpp>

#include "tools/lookup/lookup_builder.h"

namespace vxp {

// The stage's metadata record: {"version", "parameters": {"page_size", "block_size", "codec"}}.
nlohmann::json bake_lookup_record(const LookupOptions& options);

// Rewrites `package` with the lookup table of every level that has points. Returns {"stage": "bake-lookup",
// "sections": {label: stored bytes}} from the table of contents written. Throws vxp::Error (bad_input) for a
// package without points or whose points do not decode, (usage) for options check_lookup_options refuses.
nlohmann::json run_bake_lookup(const std::filesystem::path& package, const LookupOptions& options);

}  // namespace vxp
