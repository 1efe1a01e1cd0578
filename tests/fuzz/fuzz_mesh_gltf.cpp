// Fuzz target: the glTF importer through import_mesh. An input that starts with "glTF" is a GLB; one that starts
// with "DRACO" is a bare Draco stream, wrapped here into a GLB whose one primitive is KHR_draco_mesh_compression
// over it (so the fuzzer works on Draco bytes directly); anything else is glTF JSON. Buffers a seed refers to by
// file name are inlined by scripts/fuzz-seeds (data: URIs), so each input is self-contained.
#include <cstring>
#include <string>
#include <vector>

#include "draco_glb.h"
#include "fuzz_support.h"
#include "tools/mesh_import/mesh_import.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::filesystem::path path;
  if (size >= 5 && std::memcmp(data, "DRACO", 5) == 0) {
    const auto glb = vxp::fuzz::draco_glb(data, size);
    path = vxp::fuzz::write_input("input.glb", glb.data(), glb.size());
  } else if (size >= 4 && std::memcmp(data, "glTF", 4) == 0) {
    path = vxp::fuzz::write_input("input.glb", data, size);
  } else {
    path = vxp::fuzz::write_input("input.gltf", data, size);
  }
  vxp::fuzz::expect_only_vxp_errors("fuzz_mesh_gltf", [&] { (void)vxp::import_mesh(path); });
  return 0;
}
