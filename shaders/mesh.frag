#version 450
#include "gbuffer_outputs.glsl"
#include "screen_tiles.glsl"
in vec3 v_view;
in vec3 v_normal;
in vec3 v_colour;
flat in uint v_material;
uniform uint material_base;  // the mesh's first slot in the frame's material table (NO_MATERIAL: none)
in vec2 v_uv;
in float v_alpha;
// The material's base-colour texture (mesh_object.h MeshTexturing), sampled per fragment as the voxelizer samples
// it per part: it multiplies the corner colour; its alpha times the corner factor is cut at alpha_cutoff (glTF
// MASK, BLEND as MASK at 0.5; a negative cutoff draws everything).
layout(binding = UNIT_MESH_TEXTURE) uniform sampler2D base_texture;
uniform bool textured;
uniform float alpha_cutoff;
void main() {
  vec4 texel = textured ? texture(base_texture, v_uv) : vec4(1.0);
  if (alpha_cutoff >= 0.0 && v_alpha * texel.a < alpha_cutoff) discard;
  vec3 n = normalize(v_normal);
  // Seen from behind (open meshes, thin parts), a triangle is lit from the side the eye is on.
  if (!gl_FrontFacing) n = -n;
  gbuffer_albedo = vec4(v_colour * texel.rgb, 1.0);
  gbuffer_position = vec4(v_view, -v_view.z);
  gbuffer_normal = vec4(n, GBUFFER_TRIANGLE);
  gbuffer_object = object_id;
  gbuffer_smoothing = vec2(0.0);
  gbuffer_material = gbuffer_material_slot(material_base, v_material);
  drawn_tiles[screen_tile(ivec2(gl_FragCoord.xy))] = 1u;
}
