// Fuzz target: the OpenMesh importers (OBJ, OFF, STL, PLY) through import_mesh. The first byte of the input picks
// the format (its value modulo 4: obj, off, stl, ply); the rest is the file.
#include "fuzz_support.h"
#include "tools/mesh_import/mesh_import.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* const kNames[] = {"input.obj", "input.off", "input.stl", "input.ply"};
  const auto path = vxp::fuzz::write_input(kNames[data[0] % 4], data + 1, size - 1);
  vxp::fuzz::expect_only_vxp_errors("fuzz_mesh_openmesh", [&] { (void)vxp::import_mesh(path); });
  return 0;
}
