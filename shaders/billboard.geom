#version 450
// Billboards (paper 3.2, Listing 3): drops empty slots and back-facing voxels (below `backface_cos`; the
// renderer passes -2 for SSBVB slots, whose voxels the filter found visible), and emits a screen-aligned quad
// over the projected extent of the voxel's cube (the bounding rectangle of its 8 projected corners, half a
// pixel wider), so billboards of neighbouring voxels leave no gap. The fragment shader trims it to the cube.
// The point's instance comes with it, and its matrices from the frame's instance table.
#include "pixel_ray.glsl"

layout(points) in;
layout(triangle_strip, max_vertices = 4) out;

flat in uint v_point[];
flat in uvec3 v_cell[];
flat out uint g_point;
flat out uvec3 g_cell;

#include "point_fetch.glsl"

uniform mat4 projection;
#include "instance_table.glsl"
flat in uint v_instance[];
flat out uint g_instance;
uniform float backface_cos;  // drop voxels whose normal faces away further than this (cosine, e.g. -0.3)

layout(std430, binding = BINDING_BILLBOARD_STATS) buffer BillboardStats { uint billboards_emitted; };
uniform bool count_billboards;

void main() {
  uint id = v_point[0];
  if (id == EMPTY_POINT) return;
  uint instance = v_instance[0];
  mat4 model_view = frame_instances[instance].model_view;
  mat3 normal_to_view = frame_instances[instance].normal_to_view;
  VoxelPoint p = fetch_point(id, v_cell[0]);
  vec3 centre = (model_view * vec4(p.centre, 1.0)).xyz;
  vec3 normal = normalize(normal_to_view * p.normal);
  if (dot(normal, normalize(-centre)) < backface_cos) return;

  // The 8 corners in clip space from the centre and the three projected half edges: additions only.
  mat4 mvp = projection * model_view;
  vec4 clip_centre = mvp * vec4(p.centre, 1.0);
  vec4 half_x = mvp[0] * (0.5 * cell_size), half_y = mvp[1] * (0.5 * cell_size), half_z = mvp[2] * (0.5 * cell_size);
  vec2 lo = vec2(1e30), hi = vec2(-1e30);
  float z_near = 0.0;  // reversed Z (camera.h): the nearest corner has the largest depth
  bool unbounded = false;
  for (int i = 0; i < 8; ++i) {
    vec4 clip = clip_centre + ((i & 1) != 0 ? half_x : -half_x) + ((i & 2) != 0 ? half_y : -half_y) +
                ((i & 4) != 0 ? half_z : -half_z);
    // A cube reaching behind the eye (the eye in or beside it) has no bounded projection: its billboard
    // covers the viewport, and the fragment shader keeps the pixels whose rays meet it.
    if (clip.w <= 0.0) {
      unbounded = true;
      break;
    }
    vec3 ndc = clip.xyz / clip.w;
    lo = min(lo, ndc.xy);
    hi = max(hi, ndc.xy);
    z_near = max(z_near, ndc.z);
  }
  if (unbounded) {
    lo = vec2(-1.0);
    hi = vec2(1.0);
    z_near = 1.0;
  }
  vec2 margin = 1.0 / vec2(viewport_size);  // half a pixel in NDC
  lo -= margin;
  hi += margin;
  if (any(greaterThan(lo, vec2(1.0))) || any(lessThan(hi, vec2(-1.0)))) return;
  float z = clamp(z_near, 0.0, 1.0);
  if (count_billboards) atomicAdd(billboards_emitted, 1u);
  g_point = id;
  g_instance = instance;
  g_cell = v_cell[0];
  gl_Position = vec4(lo.x, lo.y, z, 1.0);
  EmitVertex();
  g_point = id;
  g_instance = instance;
  g_cell = v_cell[0];
  gl_Position = vec4(hi.x, lo.y, z, 1.0);
  EmitVertex();
  g_point = id;
  g_instance = instance;
  g_cell = v_cell[0];
  gl_Position = vec4(lo.x, hi.y, z, 1.0);
  EmitVertex();
  g_point = id;
  g_instance = instance;
  g_cell = v_cell[0];
  gl_Position = vec4(hi.x, hi.y, z, 1.0);
  EmitVertex();
  EndPrimitive();
}
