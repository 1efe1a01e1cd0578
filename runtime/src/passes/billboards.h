// Billboards (paper 3.2, Listings 2-4): points drawn as screen-facing quads over the projected extent of their
// voxels' cubes into the G-buffer, trimmed to the voxel per pixel (billboard_extent.glsl, billboard.frag), by the
// geometry shader (billboard.vert/.geom), point sprites (billboard_sprite.vert), pulled quads
// (billboard_pulled.vert), or, for the SSBVB, by their slots (instance_rect.vert, voxel_resolve.frag): the same
// G-buffer each way (RenderSettings::billboards_via). Three sources:
//   ssbvb, filled-slot draw: per group of a layer, one indirect draw of the voxels its filter appended;
//   ssbvb, the paper's W x H draw: one point per SSBVB slot, the empty ones dropped by the geometry shader;
//   points (the paper's Table 1 case): every point of the level, per group one instanced draw for its instances,
//   back-facing voxels dropped.
#pragma once

#include <vector>

#include "pass_support.h"

namespace vxp {

// How this frame draws its billboards: settings.billboards_via, `automatic` resolved for the driver, slots only
// for the SSBVB.
BillboardsVia billboards_via(const FrameContext& frame);
// The indirect draw command of every group of the plan, before its filter counts the voxels it finds.
std::vector<gpu::DrawCommand> filled_draw_commands(const FrameContext& frame);

// The SSBVB slots of `layer`, after its filter.
void draw_ssbvb_billboards(const FrameContext& frame, const PlannedLayer& layer);
// Every point of every group of `layer` (the points mode).
void draw_point_billboards(const FrameContext& frame, const PlannedLayer& layer);

}  // namespace vxp
