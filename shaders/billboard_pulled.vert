#version 450
// Billboards as pulled quads (the vertex shader alone, no geometry shader): an instanced triangle strip of four
// vertices per point, each vertex computing its point's billboard (billboard_extent.glsl) and taking one corner.
// A dropped point collapses to a degenerate quad. Points come as in billboard.vert, one per strip: the draw's
// instance `first_point + gl_InstanceID`; in the points mode, instance i of a draw of `point_count` points a copy
// is point i % point_count of copy i / point_count.
#include "pixel_ray.glsl"
#include "instance_table.glsl"
#include "billboard_extent.glsl"
uniform int first_point;
uniform int point_count;  // the points mode
flat out uint g_point;
flat out uint g_instance;
flat out uvec3 g_cell;
void main() {
  int index = first_point + gl_InstanceID;
  int copy = 0;
  if (id_source == 0) {
    copy = index / point_count;
    index = index % point_count;
  }
  billboard_point(index, copy, g_point, g_instance, g_cell);
  Billboard b;
  bool kept = billboard_of(g_point, g_instance, g_cell, gl_VertexID == 0, b);  // counted once a quad
  gl_Position = kept ? vec4((gl_VertexID & 1) != 0 ? b.hi.x : b.lo.x, (gl_VertexID & 2) != 0 ? b.hi.y : b.lo.y, b.z, 1.0)
                     : vec4(0.0);
}
