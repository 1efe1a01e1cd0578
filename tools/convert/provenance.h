// One conversion, mesh to package, as a library call: what `vxp convert MESH -o PKG` does, and what every
// item of a batch (local or on Slurm) runs. Also the record that makes a package's provenance checkable:
// the parameters and a fingerprint of the source are written into the package's metadata (stage
// "convert"), so a batch can tell an up-to-date package from one that must be made again.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "tools/proxy/enclosing_proxy.h"
#include "tools/svo/package_sections.h"
#include "vxp/formats/codec.h"

namespace vxp {

// Everything that decides a conversion's bytes besides the input file itself.
struct ConversionParameters {
  std::uint32_t level = 0;  // finest level L, 1 .. 16
  std::string texture;      // base-colour texture for a mesh whose file names none; empty: none
  pkg::Codec points_codec = pkg::Codec::zstd;
  LookupOptions lookup;
  ProxyOptions proxy;
};

// The parameters as one flat JSON object (the manifest's "parameters", metadata stage "convert"):
// {"level", "texture", "codec", "page_size": [x, y, z], "block_size", "lookup_codec", "proxy_level",
// "proxy_triangles", "proxy_margin", "proxy_adaptivity"}. Every field is always written, so two objects compare
// equal exactly when the parameters are the same.
nlohmann::json to_json(const ConversionParameters& parameters);
// Missing fields take their defaults (a hand-written manifest may give only "level"); `level` is required.
// Throws vxp::Error (bad_input) naming `where` and the field that is wrong.
ConversionParameters conversion_parameters_from_json(const nlohmann::json& json, const std::string& where);

// The content fingerprint of a file: {"size": bytes, "xxh3_128": 32 hex digits}. Reads the whole file
// (several GB/s: small beside a conversion). Throws vxp::Error (environment) if it cannot be read.
nlohmann::json file_fingerprint(const std::filesystem::path& file);

struct ConversionHooks {
  bool show_progress = false;                            // a progress bar for the voxelize stage
  std::function<void(const std::string&)> warning = {};  // import warnings; null: dropped
};

// Imports `input`, voxelizes at parameters.level, builds every section and writes `output` in one atomic
// package write (a killed conversion leaves no file under `output`). Deterministic: the same input and
// parameters give the same bytes whatever the thread count. Records metadata stage "convert":
// {"version", "parameters": to_json(parameters), "source": file_fingerprint(input), "texture": ... or null}.
// Returns the report of `vxp convert --json`: input, output, level, triangles, voxels, package_bytes,
// bytes_per_finest_voxel, seconds, peak_rss_bytes, stages (time and peak memory each), levels, warnings.
// Throws vxp::Error: bad_input for a mesh that cannot be read or holds nothing to voxelize, usage for
// impossible parameters, environment for an output that cannot be written.
nlohmann::json convert_mesh(const std::filesystem::path& input, const std::filesystem::path& output,
                            const ConversionParameters& parameters, const ConversionHooks& hooks = {});

// Why the package at `output` is not an up-to-date conversion of `input` with `parameters`, or nullopt
// if it is: it exists, its header, table of contents and metadata read back, and its "convert" record
// names the same source file (as given), the same vxp version, the same parameters and the same
// fingerprint of the input (and of the texture). Textures that the mesh file itself names (OBJ mtllib,
// glTF images) are not fingerprinted: touch the mesh, or use --force, after changing one of them.
std::optional<std::string> stale_reason(const std::filesystem::path& input, const std::filesystem::path& output,
                                        const ConversionParameters& parameters);

}  // namespace vxp
