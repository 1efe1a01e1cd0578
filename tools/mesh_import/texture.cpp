// Base-colour textures: decoded by OpenImageIO into linear RGB floats (and the alpha channel, where there is one),
// sampled bilinearly with glTF wrap modes.
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>

#include "tools/mesh_import/mesh_import.h"
#include "tools/mesh_import/texture_footprint.h"
#include "vxp/formats/error.h"

namespace vxp {
namespace {

float srgb_to_linear(float c) { return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f); }

Texture read_with(OIIO::ImageInput* input, const std::string& source) {
  if (!input) throw_bad_input(source, "texture", "cannot be read: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = input->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 || spec.depth > 1)
    throw_bad_input(source, "texture", "not a 2D image");
  const int channels = spec.nchannels;
  const std::size_t values = static_cast<std::size_t>(spec.width) * spec.height * channels;
  std::vector<float> pixels(values);
  // Read in the file's own format and convert here: asked for another format, ImageInput::read_image converts
  // through a buffer of about 64 MiB whatever the image's size (OIIO 2.4 read_scanlines), which cost 60 ms per
  // texture under AddressSanitizer, a 2x2 one too (fuzz_mesh_gltf, issue 25).
  bool read = false;
  if (spec.channelformats.empty()) {
    std::vector<std::byte> native(spec.image_bytes(true));
    read =
        input->read_image(0, 0, 0, channels, OIIO::TypeDesc::UNKNOWN, native.data()) &&
        OIIO::convert_types(spec.format, native.data(), OIIO::TypeDesc::FLOAT, pixels.data(), static_cast<int>(values));
  } else {
    read = input->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, pixels.data());
  }
  if (!read) throw_bad_input(source, "texture", "cannot be decoded: " + input->geterror());
  // 8/16-bit images are sRGB unless tagged otherwise (glTF requires sRGB base colour); float images are linear.
  const std::string space = spec.get_string_attribute("oiio:ColorSpace");
  const bool is_float = spec.format.basetype == OIIO::TypeDesc::FLOAT || spec.format.basetype == OIIO::TypeDesc::HALF;
  const bool srgb = is_float
                        ? OIIO::Strutil::iequals(space, "sRGB")
                        : !(OIIO::Strutil::iequals(space, "linear") || OIIO::Strutil::iequals(space, "scene_linear"));
  Texture texture;
  texture.source = source;
  texture.width = spec.width;
  texture.height = spec.height;
  texture.rgb.resize(static_cast<std::size_t>(spec.width) * spec.height * 3);
  for (std::size_t p = 0; p < static_cast<std::size_t>(spec.width) * spec.height; ++p) {
    for (int c = 0; c < 3; ++c) {
      float value = pixels[p * channels + std::min(c, channels < 3 ? 0 : c)];
      if (srgb) value = srgb_to_linear(std::clamp(value, 0.0f, 1.0f));
      texture.rgb[p * 3 + c] = value;
    }
  }
  // Alpha is linear coverage in any image (glTF: "the alpha channel is linear"); OIIO names its channel.
  if (spec.alpha_channel >= 0 && spec.alpha_channel < channels) {
    texture.alpha.resize(static_cast<std::size_t>(spec.width) * spec.height);
    for (std::size_t p = 0; p < texture.alpha.size(); ++p)
      texture.alpha[p] = std::clamp(pixels[p * channels + spec.alpha_channel], 0.0f, 1.0f);
  }
  input->close();
  return texture;
}

}  // namespace

Texture read_texture(const std::filesystem::path& path) {
  auto input = OIIO::ImageInput::open(path.string());
  return read_with(input.get(), path.string());
}

Texture decode_texture(const void* data, std::size_t size, const std::string& format_hint, const std::string& source) {
  OIIO::Filesystem::IOMemReader reader(data, size);
  auto input = OIIO::ImageInput::open(format_hint, nullptr, &reader);
  return read_with(input.get(), source);
}

std::array<float, 3> Texture::sample_bilinear(float u, float v, TextureWrap wrap_s, TextureWrap wrap_t) const {
  if (width <= 0 || height <= 0 || !std::isfinite(u) || !std::isfinite(v)) return {1, 1, 1};
  const detail::Footprint f = detail::footprint(width, height, u, v, wrap_s, wrap_t);
  std::array<float, 3> result{};
  for (int c = 0; c < 3; ++c) {
    auto texel = [&](int k) { return rgb[f.texel[k] * 3 + c]; };
    const float top = texel(0) * (1 - f.ax) + texel(1) * f.ax;
    const float bottom = texel(2) * (1 - f.ax) + texel(3) * f.ax;
    result[c] = top * (1 - f.ay) + bottom * f.ay;
  }
  return result;
}

}  // namespace vxp
