// Fuzz target: the glTF importer through import_mesh. An input that starts with "glTF" is a GLB; one that starts
// with "DRACO" is a bare Draco stream, wrapped here into a GLB whose one primitive is KHR_draco_mesh_compression
// over it (so the fuzzer works on Draco bytes directly); anything else is glTF JSON. Buffers a seed refers to by
// file name are inlined by scripts/fuzz-seeds (data: URIs), so each input is self-contained.
#include <cstring>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fuzz_support.h"
#include "tools/mesh_import/mesh_import.h"

namespace {

std::vector<std::uint8_t> draco_glb(const std::uint8_t* data, std::size_t size) {
  nlohmann::json doc = {
      {"asset", {{"version", "2.0"}}},
      {"extensionsUsed", {"KHR_draco_mesh_compression"}},
      {"extensionsRequired", {"KHR_draco_mesh_compression"}},
      {"buffers", {{{"byteLength", size}}}},
      {"bufferViews", {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", size}}}},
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
  std::string json = doc.dump();
  while (json.size() % 4) json.push_back(' ');
  const std::size_t bin = (size + 3) / 4 * 4;
  std::vector<std::uint8_t> out;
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

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::filesystem::path path;
  if (size >= 5 && std::memcmp(data, "DRACO", 5) == 0) {
    const auto glb = draco_glb(data, size);
    path = vxp::fuzz::write_input("input.glb", glb.data(), glb.size());
  } else if (size >= 4 && std::memcmp(data, "glTF", 4) == 0) {
    path = vxp::fuzz::write_input("input.glb", data, size);
  } else {
    path = vxp::fuzz::write_input("input.gltf", data, size);
  }
  vxp::fuzz::expect_only_vxp_errors("fuzz_mesh_gltf", [&] { (void)vxp::import_mesh(path); });
  return 0;
}
