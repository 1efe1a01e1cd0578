// Billboards (paper 3.2, Listings 2-4; billboard.vert/.geom/.frag): points drawn as screen-facing quads over the
// projected extent of their voxels' cubes into the G-buffer, trimmed to the cube per pixel. Three sources:
//   ssbvb, filled-slot draw: per group of a layer, one indirect draw of the voxels its filter appended;
//   ssbvb, the paper's W x H draw: one point per SSBVB slot, the empty ones dropped by the geometry shader;
//   points (the paper's Table 1 case): every point of the level, per group one instanced draw for its instances,
//   back-facing voxels dropped.
#pragma once

#include "pass_support.h"

namespace vxp {

// The SSBVB slots of `layer`, after its filter.
void draw_ssbvb_billboards(const FrameContext& frame, const PlannedLayer& layer);
// Every point of every group of `layer` (the points mode).
void draw_point_billboards(const FrameContext& frame, const PlannedLayer& layer);

}  // namespace vxp
