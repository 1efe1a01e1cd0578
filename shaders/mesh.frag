#version 450
#include "gbuffer_outputs.glsl"
#include "screen_tiles.glsl"
in vec3 v_view;
in vec3 v_normal;
in vec3 v_colour;
void main() {
  vec3 n = normalize(v_normal);
  // Seen from behind (open meshes, thin parts), a triangle is lit from the side the eye is on.
  if (!gl_FrontFacing) n = -n;
  gbuffer_albedo = vec4(v_colour, 1.0);
  gbuffer_position = vec4(v_view, -v_view.z);
  gbuffer_normal = vec4(n, GBUFFER_TRIANGLE);
  gbuffer_object = object_id;
  gbuffer_smoothing = vec2(0.0);
  drawn_tiles[screen_tile(ivec2(gl_FragCoord.xy))] = 1u;
}
