#version 450
// Billboards as point sprites (no geometry shader): one point per source point (billboard_extent.glsl), a square
// sprite centred on the billboard and as wide as its longer side, which the fragment shader trims to the voxel. A
// dropped point is moved out of the clip volume. GL clips a point by its centre, so a billboard whose centre lies
// off screen loses the pixels it would cover at the edge, and a sprite is at most the driver's largest point size:
// the renderer uses sprites only where its billboards are smaller than that and away from the edges
// (RenderSettings::billboards_via).
#include "pixel_ray.glsl"
#include "instance_table.glsl"
#include "billboard_extent.glsl"
flat out uint g_point;
flat out uint g_instance;
flat out uvec3 g_cell;
void main() {
  billboard_point(gl_VertexID, gl_InstanceID, g_point, g_instance, g_cell);
  Billboard b;
  if (!billboard_of(g_point, g_instance, g_cell, true, b)) {
    gl_Position = vec4(2.0, 2.0, 2.0, 1.0);
    gl_PointSize = 1.0;
    return;
  }
  vec2 pixels = (b.hi - b.lo) * 0.5 * vec2(viewport_size);
  gl_Position = vec4((b.lo + b.hi) * 0.5, b.z, 1.0);
  gl_PointSize = ceil(max(pixels.x, pixels.y)) + 1.0;
}
