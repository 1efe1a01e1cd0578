// The `raytrace` baseline (DESIGN.md "Baselines", after Laine & Karras 2010), for one instance: the traversal
// (raytrace.comp with svo_traversal.glsl), where every pixel of the instance's screen rectangle traverses the
// package's octree of the drawn level from the eye, with no proxy, and writes the point id of the first cell it
// hits into the slot buffer the SSBVB filter fills; then the resolve (voxel_resolve.frag), which writes each
// pixel's voxel into the G-buffer with the same cube surface a billboard gives (voxel_surface.glsl), so the modes
// differ only in how they find the voxel. An instance at a time by nature: no pre-pass to batch.
#pragma once

#include "pass_support.h"

namespace vxp {

// `index`: the instance's entry in the plan (and the frame's instance table).
void run_svo_raytrace(const FrameContext& frame, std::uint32_t index);
void draw_voxel_resolve(const FrameContext& frame, std::uint32_t index);

}  // namespace vxp
