// The bilinear footprint of a texture sample: the four texels around uv (glTF wrap modes) and the weights. Shared by
// Texture::sample_bilinear (texture.cpp, which the programs reach through the image module) and
// Texture::sample_alpha (texture_footprint.cpp, linked where it is called: it needs no OpenImageIO).
#pragma once

#include <cstddef>

#include "tools/mesh_import/mesh_import.h"

namespace vxp::detail {

struct Footprint {
  std::size_t texel[4];  // (y0, x0) (y0, x1) (y1, x0) (y1, x1), as pixel indices
  float ax, ay;          // the weights of x1 and y1
};

// Texel centres sit at half-integer texel coordinates. width and height > 0, u and v finite.
Footprint footprint(int width, int height, float u, float v, TextureWrap wrap_s, TextureWrap wrap_t);

}  // namespace vxp::detail
