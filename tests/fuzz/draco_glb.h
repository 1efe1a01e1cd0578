// Shared by the glTF and Draco fuzz targets: a bare Draco stream wrapped into a GLB whose one primitive is a
// KHR_draco_mesh_compression over it (POSITION is the stream's attribute 0), so the fuzzers work on Draco bytes
// directly and reach the decoder through the importer's own glTF path.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace vxp::fuzz {

// The GLB's JSON chunk for a stream of `size` bytes. The document is the same for every input but for the two byte
// lengths: it is written once with a marker where they go, and each input only splices its size in.
inline std::string draco_glb_json(std::size_t size) {
  static const std::string kMarker = "987654321987654321";
  static const std::string text = [] {
    const auto length = std::stoull(kMarker);
    nlohmann::json doc = {
        {"asset", {{"version", "2.0"}}},
        {"extensionsUsed", {"KHR_draco_mesh_compression"}},
        {"extensionsRequired", {"KHR_draco_mesh_compression"}},
        {"buffers", {{{"byteLength", length}}}},
        {"bufferViews", {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", length}}}},
        {"accessors",
         {{{"componentType", 5126}, {"count", 3}, {"type", "VEC3"}, {"min", {0, 0, 0}}, {"max", {1, 1, 1}}},
          {{"componentType", 5125}, {"count", 3}, {"type", "SCALAR"}}}},
        {"meshes",
         {{{"primitives",
            {{{"attributes", {{"POSITION", 0}}},
              {"indices", 1},
              {"extensions",
               {{"KHR_draco_mesh_compression", {{"bufferView", 0}, {"attributes", {{"POSITION", 0}}}}}}}}}}}}},
        {"nodes", {{{"mesh", 0}}}},
        {"scenes", {{{"nodes", {0}}}}},
        {"scene", 0}};
    return doc.dump();
  }();
  std::string json = text;
  const std::string length = std::to_string(size);
  for (std::size_t at = json.find(kMarker); at != std::string::npos; at = json.find(kMarker, at + length.size()))
    json.replace(at, kMarker.size(), length);
  return json;
}

inline std::vector<std::uint8_t> draco_glb(const std::uint8_t* data, std::size_t size) {
  std::string json = draco_glb_json(size);
  while (json.size() % 4) json.push_back(' ');
  const std::size_t bin = (size + 3) / 4 * 4;
  std::vector<std::uint8_t> out;
  out.reserve(12 + 8 + json.size() + 8 + bin);
  auto put = [&](std::uint32_t v) {
    const auto* b = reinterpret_cast<const std::uint8_t*>(&v);
    out.insert(out.end(), b, b + 4);
  };
  out.insert(out.end(), {'g', 'l', 'T', 'F'});
  put(2);
  put(static_cast<std::uint32_t>(12 + 8 + json.size() + 8 + bin));
  put(static_cast<std::uint32_t>(json.size()));
  put(0x4E4F534Au);  // JSON
  out.insert(out.end(), json.begin(), json.end());
  put(static_cast<std::uint32_t>(bin));
  put(0x004E4942u);  // BIN
  out.insert(out.end(), data, data + size);
  out.resize(out.size() + (bin - size), 0);
  return out;
}

}  // namespace vxp::fuzz
