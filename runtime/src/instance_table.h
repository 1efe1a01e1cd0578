// The frame's instance table (shaders/instance_table.glsl): one entry per planned instance, in the plan's order,
// which every voxel pass reads for the instance's transforms, id, tint, rectangle and appended-point bits.
#pragma once

#include "frame_materials.h"
#include "frame_plan.h"
#include "frame_targets.h"

namespace vxp {

// Uploads the plan's instances into targets.instances and binds it at BINDING_FRAME_INSTANCES; each instance's
// material base is its object's in `materials`.
void upload_instance_table(const FramePlan& plan, const FrameTargets& targets, const FrameMaterials& materials);

}  // namespace vxp
