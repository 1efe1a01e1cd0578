// Loading vxp's own modules on demand: small shared objects (dlopen) that hold the code linked against a heavy
// library, so that a command which needs none of them starts without loading it. The front end `vxp` links the
// light core (package format, GL runtime, inspect, render, bench, OBJ/PLY/STL/OFF import); OpenVDB (the pipeline
// stages), OpenImageIO (PNG/EXR, textures) and tinygltf with Draco (glTF) each sit in a module:
//   vxp-pipeline.so  voxelize, build-svo, extract-lod-points, bake-lookup, simplify-proxy, convert, batch
//   vxp-image.so     writing PNG/EXR frames, reading textures (tools/render/frame_output.h, read_texture)
//   vxp-gltf.so      glTF 2.0 / GLB import (import_mesh() of a .gltf or .glb)
// Measured (docs/GPU.md, "Start-up"): loading OpenImageIO's 260 libraries costs 300-650 ms, OpenVDB's about
// 100 ms; the core with its ten libraries starts in milliseconds.
//
// Where a module is looked for, in order: the folder named by $VXP_MODULE_DIR (then only there); the folder of
// the object asking (the executable or the module that loads another; the build tree keeps them side by side);
// that folder's VXP_MODULE_INSTALL_SUBDIR (the install layout, bin/ -> lib/vxp/). A module is opened once with
// RTLD_LAZY | RTLD_LOCAL and never closed (its code registers callbacks that live to the end of the process).
// Each module's entry point returns a table whose first two fields are its ABI number and the table's size; a
// module of another build is refused rather than called.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace vxp::modules {

// The header every module's table starts with.
struct ModuleHeader {
  std::uint32_t abi;   // the module's kAbi, which its _api.h header bumps when the table changes
  std::uint32_t size;  // sizeof the whole table
};

struct ModuleSpec {
  const char* file;     // "vxp-image.so"
  const char* entry;    // the extern "C" function returning the table: "vxp_image_module"
  const char* purpose;  // for messages: "PNG/EXR output and textures (OpenImageIO)"
  std::uint32_t abi;
  std::uint32_t size;
};

// The module's table, loaded on the first call. Throws vxp::Error (environment) naming the module's purpose,
// every path tried and the loader's message, when the file is missing, cannot be loaded, has no entry point
// or is of another build.
const ModuleHeader& load_module(const ModuleSpec& spec);

// The folders load_module() searches, in order (see above).
std::vector<std::filesystem::path> module_search_dirs();

}  // namespace vxp::modules
