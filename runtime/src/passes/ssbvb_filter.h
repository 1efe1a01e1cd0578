// The voxel filter (paper 4.2.2 step 3, Listing 1; ssbvb_filter.comp) of one layer of the plan: per group (one
// package at one level), one dispatch over the group's 8x8 tiles that marches the level's lookup table from each
// pixel's proxy entry and writes the first voxel hit into the pixel's SSBVB slot, and, for the filled-slot draw,
// appends each voxel found once to the group's part of the filled list and advances its indirect draw command.
#pragma once

#include "pass_support.h"

namespace vxp {

// Once a frame, before its layers: the plan's tiles, a zeroed indirect draw command per group (its first vertex
// the group's part of the filled list), the pre-pass survivors cleared, and the buffers every layer binds.
void upload_filter_work(const FrameContext& frame);
void run_ssbvb_filter(const FrameContext& frame, const PlannedLayer& layer);

}  // namespace vxp
