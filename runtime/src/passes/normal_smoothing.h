// Screen-space smoothing of voxel normals (paper 3.3, Eq. 1; smooth_normals.frag) into the smoothed target, over the
// tiles the G-buffer got anything in: a 3x3 Gaussian on voxel pixels, with each instance's own distance unit and
// depth tolerance; every other pixel keeps its normal bit for bit (paper 5.3).
#pragma once

#include "pass_support.h"

namespace vxp {

void draw_normal_smoothing(const FrameContext& frame, const Camera& camera);

}  // namespace vxp
