// Base-colour textures: decoded by OpenImageIO into linear RGB floats (and the alpha channel, where there is one),
// sampled bilinearly with glTF wrap modes.
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "tools/mesh_import/mesh_import.h"
#include "tools/mesh_import/texture_footprint.h"
#include "vxp/formats/error.h"

namespace vxp {
namespace {

float srgb_to_linear(float c) { return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f); }

// What OIIO::convert_types makes of each 8-bit value (linear), and that value decoded from sRGB: built once, so an
// 8-bit texture (PNG, JPEG: nearly every glTF texture) costs a table look-up per channel instead of a conversion
// buffer and a powf (which were two thirds of fuzz_mesh_gltf's time on a textured input, issue 25). The values are
// the ones the per-pixel path gives.
struct ByteTables {
  std::array<float, 256> linear{};
  std::array<float, 256> srgb{};
  ByteTables() {
    std::array<unsigned char, 256> bytes{};
    for (int b = 0; b < 256; ++b) bytes[b] = static_cast<unsigned char>(b);
    OIIO::convert_types(OIIO::TypeDesc::UINT8, bytes.data(), OIIO::TypeDesc::FLOAT, linear.data(), 256);
    for (int b = 0; b < 256; ++b) srgb[b] = srgb_to_linear(std::clamp(linear[b], 0.0f, 1.0f));
  }
};

const ByteTables& byte_tables() {
  static const ByteTables tables;
  return tables;
}

// 8/16-bit images are sRGB unless tagged otherwise (glTF requires sRGB base colour); float images are linear.
bool is_srgb(const OIIO::ImageSpec& spec) {
  const std::string space = spec.get_string_attribute("oiio:ColorSpace");
  const bool is_float = spec.format.basetype == OIIO::TypeDesc::FLOAT || spec.format.basetype == OIIO::TypeDesc::HALF;
  return is_float ? OIIO::Strutil::iequals(space, "sRGB")
                  : !(OIIO::Strutil::iequals(space, "linear") || OIIO::Strutil::iequals(space, "scene_linear"));
}

// The texture of the image `spec` describes, value i of which (pixel i / nchannels, channel i % nchannels) is
// colour(i) as a linear colour and alpha(i) as coverage; a grey image fills R, G and B.
template <typename Colour, typename Alpha>
Texture texture_of(const OIIO::ImageSpec& spec, const std::string& source, Colour colour, Alpha alpha) {
  const int channels = spec.nchannels;
  const std::size_t count = static_cast<std::size_t>(spec.width) * spec.height;
  Texture texture;
  texture.source = source;
  texture.width = spec.width;
  texture.height = spec.height;
  texture.rgb.resize(count * 3);
  for (std::size_t p = 0; p < count; ++p)
    for (int c = 0; c < 3; ++c) texture.rgb[p * 3 + c] = colour(p * channels + std::min(c, channels < 3 ? 0 : c));
  // Alpha is linear coverage in any image (glTF: "the alpha channel is linear"); OIIO names its channel.
  if (spec.alpha_channel >= 0 && spec.alpha_channel < channels) {
    texture.alpha.resize(count);
    for (std::size_t p = 0; p < count; ++p)
      texture.alpha[p] = std::clamp(alpha(p * channels + spec.alpha_channel), 0.0f, 1.0f);
  }
  return texture;
}

// Takes the input's error message, whatever way read_with leaves: OpenImageIO 2.4 keeps it in a per-thread map
// until geterror() takes it, so an image that warned or was refused for its shape left an entry behind for the
// rest of the process (a batch conversion's memory grew by one per such texture, and fuzz_mesh_gltf ran a leak
// check after each such input).
struct ErrorsTaken {
  OIIO::ImageInput* input;
  ~ErrorsTaken() { (void)input->geterror(); }
};

Texture read_with(OIIO::ImageInput* input, const std::string& source) {
  if (!input) throw_bad_input(source, "texture", "cannot be read: " + OIIO::geterror());
  const ErrorsTaken taken{input};
  const OIIO::ImageSpec& spec = input->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 || spec.depth > 1)
    throw_bad_input(source, "texture", "not a 2D image");
  const int channels = spec.nchannels;
  const std::size_t values = static_cast<std::size_t>(spec.width) * spec.height * channels;
  const bool srgb = is_srgb(spec);
  // Read in the file's own format and convert here: asked for another format, ImageInput::read_image converts
  // through a buffer of about 64 MiB whatever the image's size (OIIO 2.4 read_scanlines), which cost 60 ms per
  // texture under AddressSanitizer, a 2x2 one too (fuzz_mesh_gltf, issue 25).
  if (spec.channelformats.empty() && spec.format == OIIO::TypeDesc::UINT8) {
    std::vector<unsigned char> native(values);
    if (!input->read_image(0, 0, 0, channels, OIIO::TypeDesc::UNKNOWN, native.data()))
      throw_bad_input(source, "texture", "cannot be decoded: " + input->geterror());
    const ByteTables& tables = byte_tables();
    const std::array<float, 256>& colour = srgb ? tables.srgb : tables.linear;
    Texture texture = texture_of(
        spec, source, [&](std::size_t i) { return colour[native[i]]; },
        [&](std::size_t i) { return tables.linear[native[i]]; });
    input->close();
    return texture;
  }
  std::vector<float> pixels(values);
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
  Texture texture = texture_of(
      spec, source, [&](std::size_t i) { return srgb ? srgb_to_linear(std::clamp(pixels[i], 0.0f, 1.0f)) : pixels[i]; },
      [&](std::size_t i) { return pixels[i]; });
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
