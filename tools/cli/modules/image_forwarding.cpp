// The image functions as the front end and the pipeline module see them: each loads vxp-image.so on its first
// call and forwards to the real one there (image_module_api.h). Linked as objects (not from an archive) ahead of
// tools/render and tools/mesh_import, so that the linker never takes frame_output.o or texture.o, and with them
// OpenImageIO, into the program.
#include "image_module_api.h"
#include "tools/render/frame_output.h"

namespace vxp {

namespace {

const modules::ImageModule& image_module() {
  return reinterpret_cast<const modules::ImageModule&>(modules::load_module(modules::kImageModule));
}

}  // namespace

void write_colour_image(const FrameImages& frame, const std::filesystem::path& path) {
  image_module().write_colour_image(frame, path);
}

void write_aux_exr(const FrameImages& frame, const std::filesystem::path& path) {
  image_module().write_aux_exr(frame, path);
}

void check_image_path(const std::string& option, const std::filesystem::path& path, bool exr_only) {
  image_module().check_image_path(option, path, exr_only);
}

std::filesystem::path numbered_path(const std::filesystem::path& path, int frame) {
  return image_module().numbered_path(path, frame);
}

Texture read_texture(const std::filesystem::path& path) { return image_module().read_texture(path); }

Texture decode_texture(const void* data, std::size_t size, const std::string& format_hint, const std::string& source) {
  return image_module().decode_texture(data, size, format_hint, source);
}

std::array<float, 3> Texture::sample_bilinear(float u, float v, TextureWrap wrap_s, TextureWrap wrap_t) const {
  return image_module().sample_bilinear(*this, u, v, wrap_s, wrap_t);
}

}  // namespace vxp
