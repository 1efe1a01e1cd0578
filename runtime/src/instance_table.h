// The frame's instance table (shaders/instance_table.glsl): one entry per planned instance, in the plan's order,
// which every voxel pass reads for the instance's transforms, id, tint, rectangle and appended-point bits.
#pragma once

#include "frame_plan.h"
#include "frame_targets.h"

namespace vxp {

// Uploads the plan's instances into targets.instances and binds it at BINDING_FRAME_INSTANCES.
void upload_instance_table(const FramePlan& plan, const FrameTargets& targets);

}  // namespace vxp
