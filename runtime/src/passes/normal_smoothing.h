// Screen-space smoothing of voxel normals (paper 3.3, Eq. 1; smooth_normals.frag): the smoothed target starts as
// a copy of the normals, then the stencil limits the 3x3 Gaussian to voxel pixels, so triangle pixels keep their
// normals bit for bit (paper 5.3).
#pragma once

#include "pass_support.h"

namespace vxp {

void draw_normal_smoothing(const FrameContext& frame, const Camera& camera);

}  // namespace vxp
