// vxp-image.so's entry point: the table of the real image functions (image_module_api.h), linked from
// tools/render (frame_output.cpp) and tools/mesh_import (texture.cpp) with OpenImageIO.
#include "image_module_api.h"
#include "tools/render/frame_output.h"

namespace {

std::array<float, 3> sample_bilinear(const vxp::Texture& texture, float u, float v, vxp::TextureWrap wrap_s,
                                     vxp::TextureWrap wrap_t) {
  return texture.sample_bilinear(u, v, wrap_s, wrap_t);
}

}  // namespace

extern "C" __attribute__((visibility("default"))) const vxp::modules::ModuleHeader* vxp_image_module() {
  using vxp::modules::ImageModule;
  static const ImageModule table{{ImageModule::kAbi, sizeof(ImageModule)},
                                 &vxp::write_colour_image,
                                 &vxp::write_aux_exr,
                                 &vxp::check_image_path,
                                 &vxp::numbered_path,
                                 &vxp::read_texture,
                                 &vxp::decode_texture,
                                 &sample_bilinear};
  return &table.header;
}
