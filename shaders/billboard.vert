#version 450
// Billboards drawn by the geometry shader (paper 3.2, Listing 2): one point per source point (billboard_extent.glsl:
// the voxels the filter found, drawn indirectly; every SSBVB slot, the paper's W x H points; or every point of the
// level, the `points` mode, paper Table 1). No vertex attributes: the point, its instance and cell go on to
// billboard.geom.
#include "pixel_ray.glsl"
#include "instance_table.glsl"
#include "billboard_extent.glsl"
flat out uint v_point;
flat out uint v_instance;
flat out uvec3 v_cell;
void main() { billboard_point(gl_VertexID, gl_InstanceID, v_point, v_instance, v_cell); }
