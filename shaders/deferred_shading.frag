#version 450
// Deferred shading (paper 3.3, 5.3 step 6): up to four directional lights plus ambient on the G-buffer with the
// smoothed normals, one model for every mode. A pixel whose material slot names an entry of the frame's material
// table (runtime/src/frame_materials.h) is shaded with glTF 2.0's metallic-roughness BRDF (glTF spec, Appendix B:
// Lambert diffuse, GGX distribution, height-correlated Smith visibility, Schlick Fresnel) plus its emissive
// colour; one without (a source without such materials) with the plain model, Lambert or Blinn-Phong. Lights are
// scaled so that a white Lambert surface facing a light of colour 1 takes 1 in both. Output is sRGB-encoded;
// alpha is 0 where nothing was drawn.
#include "gpu_contracts.glsl"
layout(binding = UNIT_GBUFFER_FIRST) uniform sampler2D gbuffer_albedo;
layout(binding = UNIT_GBUFFER_POSITION) uniform sampler2D gbuffer_position;
layout(binding = UNIT_GBUFFER_THIRD) uniform sampler2D gbuffer_normal;  // the smoothed normals
layout(binding = UNIT_GBUFFER_MATERIAL) uniform usampler2D gbuffer_material;
struct FrameMaterial {
  vec4 emissive_metallic;  // rgb: emissive, linear; a: metallic
  vec4 roughness;          // x: perceptual roughness
};
layout(std430, binding = BINDING_FRAME_MATERIALS) readonly buffer FrameMaterials { FrameMaterial frame_materials[]; };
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

const float PI = 3.14159265358979;

vec3 linear_to_srgb(vec3 c) {
  c = clamp(c, 0.0, 1.0);
  return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, greaterThan(c, vec3(0.0031308)));
}

// The plain model: Lambert, or Blinn-Phong with a fixed highlight.
vec3 shade_plain(vec3 albedo, vec3 n, vec3 to_eye) {
  vec3 diffuse = vec3(0.0), highlight = vec3(0.0);
  for (int i = 0; i < light_count; ++i) {
    float lambert = max(dot(n, light_direction[i]), 0.0);
    diffuse += light_colour[i] * lambert;
    if (blinn_phong && lambert > 0.0) {
      vec3 h = normalize(light_direction[i] + to_eye);
      highlight += light_colour[i] * (specular * pow(max(dot(n, h), 0.0), shininess));
    }
  }
  return albedo * (ambient + (1.0 - ambient) * diffuse) + highlight;
}

// glTF metallic-roughness (Appendix B). Ambient light is uniform, taken as reflected by the diffuse colour plus
// F0 (the specular colour seen head-on), the split-sum limit for a rough surface.
vec3 shade_metallic_roughness(vec3 albedo, vec3 n, vec3 to_eye, FrameMaterial m) {
  float metallic = m.emissive_metallic.a;
  // Roughness below 0.03 makes the GGX peak narrower than a pixel's normal: clamped, as viewers do.
  float alpha = max(m.roughness.x, 0.03);
  alpha *= alpha;
  float alpha2 = alpha * alpha;
  vec3 c_diff = mix(albedo, vec3(0.0), metallic);
  vec3 f0 = mix(vec3(0.04), albedo, metallic);
  float n_v = max(dot(n, to_eye), 1e-4);
  vec3 lit = vec3(0.0);
  for (int i = 0; i < light_count; ++i) {
    vec3 l = light_direction[i];
    float n_l = dot(n, l);
    if (n_l <= 0.0) continue;
    vec3 h = normalize(l + to_eye);
    float n_h = max(dot(n, h), 0.0), v_h = max(dot(to_eye, h), 0.0);
    vec3 fresnel = f0 + (1.0 - f0) * pow(1.0 - v_h, 5.0);
    float d = n_h * n_h * (alpha2 - 1.0) + 1.0;
    float distribution = alpha2 / (PI * d * d);
    float visibility = 0.5 / (n_l * sqrt(n_v * n_v * (1.0 - alpha2) + alpha2) +
                              n_v * sqrt(n_l * n_l * (1.0 - alpha2) + alpha2));
    vec3 brdf = (1.0 - fresnel) * c_diff / PI + fresnel * distribution * visibility;
    lit += PI * light_colour[i] * brdf * n_l;
  }
  return ambient * (c_diff + f0) + (1.0 - ambient) * lit + m.emissive_metallic.rgb;
}

void main() {
  ivec2 pixel = ivec2(gl_FragCoord.xy);
  vec4 albedo = texelFetch(gbuffer_albedo, pixel, 0);
  if (albedo.a == 0.0) {
    colour = vec4(linear_to_srgb(background), 0.0);
    return;
  }
  vec3 n = normalize(texelFetch(gbuffer_normal, pixel, 0).xyz);
  vec3 to_eye = normalize(-texelFetch(gbuffer_position, pixel, 0).xyz);
  uint slot = texelFetch(gbuffer_material, pixel, 0).r;
  vec3 lit = slot < uint(frame_materials.length())
                 ? shade_metallic_roughness(albedo.rgb, n, to_eye, frame_materials[slot])
                 : shade_plain(albedo.rgb, n, to_eye);
  colour = vec4(linear_to_srgb(lit), 1.0);
}
