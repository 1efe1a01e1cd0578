#version 450
// Deferred shading (paper 3.3, 5.3 step 6): up to four directional lights plus ambient, Lambert or Blinn-Phong, on
// the G-buffer with the smoothed normals. Output is sRGB-encoded; alpha is 0 where nothing was drawn.
#include "gpu_contracts.glsl"
layout(binding = UNIT_GBUFFER_FIRST) uniform sampler2D gbuffer_albedo;
layout(binding = UNIT_GBUFFER_POSITION) uniform sampler2D gbuffer_position;
layout(binding = UNIT_GBUFFER_FIRST + 2) uniform sampler2D gbuffer_normal;  // the smoothed normals
const int MAX_LIGHTS = 4;  // renderer.h kMaxLights
uniform int light_count;
uniform vec3 light_direction[MAX_LIGHTS];  // view space, towards the light, unit
uniform vec3 light_colour[MAX_LIGHTS];     // linear
uniform float ambient;
uniform bool blinn_phong;
uniform float specular;
uniform float shininess;
uniform vec3 background;  // linear
layout(location = 0) out vec4 colour;

vec3 linear_to_srgb(vec3 c) {
  c = clamp(c, 0.0, 1.0);
  return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, greaterThan(c, vec3(0.0031308)));
}

void main() {
  ivec2 pixel = ivec2(gl_FragCoord.xy);
  vec4 albedo = texelFetch(gbuffer_albedo, pixel, 0);
  if (albedo.a == 0.0) {
    colour = vec4(linear_to_srgb(background), 0.0);
    return;
  }
  vec3 n = normalize(texelFetch(gbuffer_normal, pixel, 0).xyz);
  vec3 view = texelFetch(gbuffer_position, pixel, 0).xyz;
  vec3 diffuse = vec3(0.0), highlight = vec3(0.0);
  for (int i = 0; i < light_count; ++i) {
    float lambert = max(dot(n, light_direction[i]), 0.0);
    diffuse += light_colour[i] * lambert;
    if (blinn_phong && lambert > 0.0) {
      vec3 h = normalize(light_direction[i] + normalize(-view));
      highlight += light_colour[i] * (specular * pow(max(dot(n, h), 0.0), shininess));
    }
  }
  vec3 lit = albedo.rgb * (ambient + (1.0 - ambient) * diffuse) + highlight;
  colour = vec4(linear_to_srgb(lit), 1.0);
}
