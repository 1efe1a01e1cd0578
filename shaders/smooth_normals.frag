#version 450
// Screen-space smoothing of voxel normals (paper 3.3): a 3x3 Gaussian whose taps are `intensity` pixels
// apart, the intensity from Eq. 1 of the paper,
//     I = max(0, min(MaxI / (Dist - MinDist)^2, MaxI)),
// with Dist the eye-to-surface distance reconstructed per pixel from the linear depth and the inverse
// projection (paper 3.3.2), in units of the distance unit of the pixel's own instance (its bounding radius, so one
// setting suits models of any scale, and each instance of a scene is smoothed for its own distance). Voxel pixels
// only (paper 5.3: the G-buffer says what drew each pixel, as the stencil does); every other pixel keeps its normal
// bit for bit. Taps read only voxel texels of the same object at a depth within the instance's tolerance, so
// smoothing crosses neither an object's boundary nor a depth step. Drawn over the tiles where something was drawn
// (tile_quad.vert).
#include "gpu_contracts.glsl"
layout(binding = UNIT_GBUFFER_FIRST) uniform sampler2D gbuffer_normal;
layout(binding = UNIT_GBUFFER_POSITION) uniform sampler2D gbuffer_position;
layout(binding = UNIT_GBUFFER_THIRD) uniform sampler2D gbuffer_smoothing;  // x distance unit, y depth tolerance
layout(binding = UNIT_GBUFFER_OBJECT) uniform usampler2D gbuffer_object;
uniform mat4 inverse_projection;
uniform ivec2 viewport_size;
uniform float max_intensity;  // MaxI, pixels
uniform float min_distance;   // MinDist, in distance units
layout(location = 0) out vec4 smoothed;

const float GBUFFER_VOXEL = 1.0;  // gbuffer_outputs.glsl

// The view-space eye-to-pixel distance from linear depth: the inverse projection gives the pixel's ray. NDC z = 1
// is the near plane of the reversed-Z projection (camera.h): a finite point on every pixel's ray, where the far
// plane (at infinity) has none.
float eye_distance(ivec2 pixel, float linear_depth) {
  vec2 ndc = (vec2(pixel) + 0.5) / vec2(viewport_size) * 2.0 - 1.0;
  vec4 near_point = inverse_projection * vec4(ndc, 1.0, 1.0);
  vec3 ray = near_point.xyz / near_point.w;
  return length(ray * (linear_depth / -ray.z));
}

// Bilinear tap over voxel texels of `object` within `tolerance` of `depth` only; returns (sum of weighted normals,
// sum of weights).
vec4 tap(vec2 position, float depth, float tolerance, uint object) {
  vec2 base = floor(position - 0.5);
  vec2 f = position - 0.5 - base;
  vec4 sum = vec4(0.0);
  for (int j = 0; j < 2; ++j) {
    for (int i = 0; i < 2; ++i) {
      ivec2 texel = clamp(ivec2(base) + ivec2(i, j), ivec2(0), viewport_size - 1);
      vec4 n = texelFetch(gbuffer_normal, texel, 0);
      float d = texelFetch(gbuffer_position, texel, 0).w;
      float w = (i == 0 ? 1.0 - f.x : f.x) * (j == 0 ? 1.0 - f.y : f.y);
      if (n.w == GBUFFER_VOXEL && abs(d - depth) <= tolerance && texelFetch(gbuffer_object, texel, 0).r == object)
        sum += vec4(n.xyz, 1.0) * w;
    }
  }
  return sum;
}

void main() {
  ivec2 pixel = ivec2(gl_FragCoord.xy);
  vec4 centre = texelFetch(gbuffer_normal, pixel, 0);
  vec2 parameters = texelFetch(gbuffer_smoothing, pixel, 0).xy;
  if (centre.w != GBUFFER_VOXEL || parameters.x <= 0.0) {
    smoothed = centre;
    return;
  }
  float depth = texelFetch(gbuffer_position, pixel, 0).w;
  float dist = eye_distance(pixel, depth) / parameters.x;
  float d = max(dist - min_distance, 1e-6);
  float intensity = max(0.0, min(max_intensity / (d * d), max_intensity));
  if (intensity <= 0.0) {
    smoothed = centre;
    return;
  }
  uint object = texelFetch(gbuffer_object, pixel, 0).r;
  const float kernel[3] = float[3](1.0, 2.0, 1.0);
  vec4 sum = vec4(0.0);
  for (int y = -1; y <= 1; ++y)
    for (int x = -1; x <= 1; ++x)
      sum += tap(gl_FragCoord.xy + vec2(x, y) * intensity, depth, parameters.y, object) * (kernel[x + 1] * kernel[y + 1]);
  smoothed = sum.w > 0.0 ? vec4(normalize(sum.xyz), centre.w) : centre;
}
