// Fuzz target: Draco mesh streams (KHR_draco_mesh_compression primitives) through import_mesh. Every input is a
// bare Draco stream, wrapped into a GLB (draco_glb.h), so no execution is spent on glTF JSON; the seeds are the
// Draco streams of the Draco-compressed assimp-testmodels glTF files (scripts/fuzz-seeds).
#include "draco_glb.h"
#include "fuzz_support.h"
#include "tools/mesh_import/mesh_import.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto glb = vxp::fuzz::draco_glb(data, size);
  const auto path = vxp::fuzz::write_input("input.glb", glb.data(), glb.size());
  vxp::fuzz::expect_only_vxp_errors("fuzz_mesh_draco", [&] { (void)vxp::import_mesh(path); });
  return 0;
}
