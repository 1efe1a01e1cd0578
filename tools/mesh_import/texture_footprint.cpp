// The bilinear footprint of a texture sample (texture_footprint.h), and the alpha sample built on it.
#include "tools/mesh_import/texture_footprint.h"

#include <algorithm>
#include <cmath>

namespace vxp {
namespace detail {
namespace {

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

Footprint footprint(int width, int height, float u, float v, TextureWrap wrap_s, TextureWrap wrap_t) {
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
  Footprint f;
  for (int k = 0; k < 4; ++k) f.texel[k] = static_cast<std::size_t>(ys[k >> 1]) * width + xs[k & 1];
  f.ax = ax;
  f.ay = ay;
  return f;
}

}  // namespace detail

float Texture::sample_alpha(float u, float v, TextureWrap wrap_s, TextureWrap wrap_t) const {
  if (alpha.empty() || width <= 0 || height <= 0 || !std::isfinite(u) || !std::isfinite(v)) return 1;
  const detail::Footprint f = detail::footprint(width, height, u, v, wrap_s, wrap_t);
  const float top = alpha[f.texel[0]] * (1 - f.ax) + alpha[f.texel[1]] * f.ax;
  const float bottom = alpha[f.texel[2]] * (1 - f.ax) + alpha[f.texel[3]] * f.ax;
  return top * (1 - f.ay) + bottom * f.ay;
}

}  // namespace vxp
