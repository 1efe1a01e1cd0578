// Base-colour textures: decoded by OpenImageIO into linear RGB floats, sampled bilinearly with glTF wrap modes.
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>

#include "tools/mesh_import/mesh_import.h"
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
  input->close();
  return texture;
}

// Texel index along one axis for a (possibly out of range) integer texel coordinate.
int wrap_index(int i, int size, TextureWrap wrap) {
  switch (wrap) {
    case TextureWrap::clamp_to_edge:
      return std::clamp(i, 0, size - 1);
    case TextureWrap::mirrored_repeat: {
      const int period = 2 * size;
      int m = i % period;
      if (m < 0) m += period;
      return m < size ? m : period - 1 - m;
    }
    case TextureWrap::repeat:
    default: {
      int m = i % size;
      return m < 0 ? m + size : m;
    }
  }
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
  // Texel centres sit at half-integer texel coordinates.
  const double x = static_cast<double>(u) * width - 0.5;
  const double y = static_cast<double>(v) * height - 0.5;
  const double fx = std::floor(x), fy = std::floor(y);
  const float ax = static_cast<float>(x - fx), ay = static_cast<float>(y - fy);
  // Coordinates far outside [0, 1] would overflow int; fold them into a few periods first (exact for repeat
  // and mirrored repeat, whose periods divide 2 * size; clamp does not care).
  auto to_int = [](double f, int size) {
    const double period = 2.0 * size;
    const double folded = f - period * std::floor(f / period);
    return static_cast<int>(folded);
  };
  const int x0 =
      wrap_s == TextureWrap::clamp_to_edge ? static_cast<int>(std::clamp(fx, -1.0, double(width))) : to_int(fx, width);
  const int y0 = wrap_t == TextureWrap::clamp_to_edge ? static_cast<int>(std::clamp(fy, -1.0, double(height)))
                                                      : to_int(fy, height);
  const int xs[2] = {wrap_index(x0, width, wrap_s), wrap_index(x0 + 1, width, wrap_s)};
  const int ys[2] = {wrap_index(y0, height, wrap_t), wrap_index(y0 + 1, height, wrap_t)};
  std::array<float, 3> result{};
  for (int c = 0; c < 3; ++c) {
    auto texel = [&](int yi, int xi) { return rgb[(static_cast<std::size_t>(ys[yi]) * width + xs[xi]) * 3 + c]; };
    const float top = texel(0, 0) * (1 - ax) + texel(0, 1) * ax;
    const float bottom = texel(1, 0) * (1 - ax) + texel(1, 1) * ax;
    result[c] = top * (1 - ay) + bottom * ay;
  }
  return result;
}

}  // namespace vxp
