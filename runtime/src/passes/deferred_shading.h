// Deferred shading (paper 3.3, 5.3 step 6; deferred_shading.frag): the lights and ambient of the settings, Lambert
// or Blinn-Phong, on the G-buffer with the smoothed normals, into the sRGB colour target (alpha 0 where nothing
// was drawn).
#pragma once

#include "pass_support.h"

namespace vxp {

void draw_deferred_shading(const FrameContext& frame);

}  // namespace vxp
