// The image module (vxp-image.so): everything of vxp that calls OpenImageIO, whose 260 shared libraries
// (FFmpeg, OpenCV, ...) cost 300-650 ms to load. The front end and the pipeline module define the functions of
// tools/render/frame_output.h and the texture functions of tools/mesh_import/mesh_import.h as forwarders
// (image_forwarding.cpp) that load this module on their first call; the module holds the real ones, linked
// from the same static libraries every test links directly.
#pragma once

#include <array>
#include <cstddef>
#include <filesystem>
#include <string>

#include "module_loader.h"
#include "tools/mesh_import/mesh_import.h"
#include "vxp/runtime/renderer.h"

namespace vxp::modules {

struct ImageModule {
  // Bump when a field below changes: a module of another build is refused (module_loader.h).
  static constexpr std::uint32_t kAbi = 2;
  ModuleHeader header;
  void (*write_colour_image)(const FrameImages& frame, const std::filesystem::path& path);
  void (*write_aux_exr)(const FrameImages& frame, const std::filesystem::path& path);
  void (*check_image_path)(const std::string& option, const std::filesystem::path& path, bool exr_only);
  std::filesystem::path (*numbered_path)(const std::filesystem::path& path, int frame);
  Texture (*read_texture)(const std::filesystem::path& path);
  Texture (*decode_texture)(const void* data, std::size_t size, const std::string& format_hint,
                            const std::string& source);
  std::array<float, 3> (*sample_bilinear)(const Texture& texture, float u, float v, TextureWrap wrap_s,
                                          TextureWrap wrap_t);
};

inline constexpr ModuleSpec kImageModule{"vxp-image.so", "vxp_image_module",
                                         "PNG/EXR output and textures (OpenImageIO)", ImageModule::kAbi,
                                         sizeof(ImageModule)};

}  // namespace vxp::modules
