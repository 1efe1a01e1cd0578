#version 450
// Screen-space smoothing of voxel normals (paper 3.3): a 3x3 Gaussian whose taps are `intensity` pixels
// apart, the intensity from Eq. 1 of the paper,
//     I = max(0, min(MaxI / (Dist - MinDist)^2, MaxI)),
// with Dist the eye-to-surface distance reconstructed per pixel from the linear depth and the inverse
// projection (paper 3.3.2), in units of `distance_unit` (the object's bounding radius, so one setting
// suits models of any scale). Runs only on voxel pixels (stencil, paper 5.3); taps read only voxel texels
// at a similar depth, so a silhouette does not bend the normals of what lies behind it.
#include "gpu_contracts.glsl"
layout(binding = UNIT_GBUFFER_FIRST) uniform sampler2D gbuffer_normal;
layout(binding = UNIT_GBUFFER_POSITION) uniform sampler2D gbuffer_position;
uniform mat4 inverse_projection;
uniform ivec2 viewport_size;
uniform float max_intensity;   // MaxI, pixels
uniform float min_distance;    // MinDist, in distance units
uniform float distance_unit;
uniform float depth_tolerance;  // view-space depth difference beyond which a tap is ignored
layout(location = 0) out vec4 smoothed;

// The view-space eye-to-pixel distance from linear depth: the inverse projection gives the pixel's ray. NDC z = 1
// is the near plane of the reversed-Z projection (camera.h): a finite point on every pixel's ray, where the far
// plane (at infinity) has none.
float eye_distance(ivec2 pixel, float linear_depth) {
  vec2 ndc = (vec2(pixel) + 0.5) / vec2(viewport_size) * 2.0 - 1.0;
  vec4 near_point = inverse_projection * vec4(ndc, 1.0, 1.0);
  vec3 ray = near_point.xyz / near_point.w;
  return length(ray * (linear_depth / -ray.z));
}

// Bilinear tap over voxel texels near `depth` only; returns (sum of weighted normals, sum of weights).
vec4 tap(vec2 position, float depth) {
  vec2 base = floor(position - 0.5);
  vec2 f = position - 0.5 - base;
  vec4 sum = vec4(0.0);
  for (int j = 0; j < 2; ++j) {
    for (int i = 0; i < 2; ++i) {
      ivec2 texel = clamp(ivec2(base) + ivec2(i, j), ivec2(0), viewport_size - 1);
      vec4 n = texelFetch(gbuffer_normal, texel, 0);
      float d = texelFetch(gbuffer_position, texel, 0).w;
      float w = (i == 0 ? 1.0 - f.x : f.x) * (j == 0 ? 1.0 - f.y : f.y);
      if (n.w == 1.0 && abs(d - depth) <= depth_tolerance) sum += vec4(n.xyz, 1.0) * w;
    }
  }
  return sum;
}

void main() {
  ivec2 pixel = ivec2(gl_FragCoord.xy);
  vec4 centre = texelFetch(gbuffer_normal, pixel, 0);
  float depth = texelFetch(gbuffer_position, pixel, 0).w;
  float dist = eye_distance(pixel, depth) / distance_unit;
  float d = max(dist - min_distance, 1e-6);
  float intensity = max(0.0, min(max_intensity / (d * d), max_intensity));
  if (intensity <= 0.0) {
    smoothed = centre;
    return;
  }
  const float kernel[3] = float[3](1.0, 2.0, 1.0);
  vec4 sum = vec4(0.0);
  for (int y = -1; y <= 1; ++y)
    for (int x = -1; x <= 1; ++x)
      sum += tap(gl_FragCoord.xy + vec2(x, y) * intensity, depth) * (kernel[x + 1] * kernel[y + 1]);
  smoothed = sum.w > 0.0 ? vec4(normalize(sum.xyz), centre.w) : centre;
}
