// A conversion's provenance: everything that decides its bytes (the parameters) and a fingerprint of its source,
// written into the package's metadata (stage "convert") so that a batch can tell an up-to-date package from one
// that must be made again without converting anything.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "tools/lookup/lookup_builder.h"
#include "tools/proxy/enclosing_proxy.h"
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

// The metadata record of stage "convert": {"version", "parameters": to_json(parameters), "source":
// file_fingerprint(input), "texture": file_fingerprint(texture) or null}. Taken before the input is read, so
// that an input rewritten during the conversion reads as changed later.
nlohmann::json provenance_record(const std::filesystem::path& input, const ConversionParameters& parameters);

// Why the package at `output` is not an up-to-date conversion of `input` with `parameters`, or nullopt
// if it is: it exists, its header, table of contents and metadata read back, and its "convert" record
// names the same source file (as given), the same vxp version, the same parameters and the same
// fingerprint of the input (and of the texture). Textures that the mesh file itself names (OBJ mtllib,
// glTF images) are not fingerprinted: touch the mesh, or use --force, after changing one of them.
std::optional<std::string> stale_reason(const std::filesystem::path& input, const std::filesystem::path& output,
                                        const ConversionParameters& parameters);

}  // namespace vxp
