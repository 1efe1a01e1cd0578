// Proxy pre-pass (paper 4.2.2 step 2) of one layer of the plan: the entry targets cleared over the layer's
// rectangles (rect_clear.vert/.frag: one instanced draw), then one instanced draw of the enclosing proxy per
// pre-pass draw of the layer (proxy_prepass.vert/.frag), each fragment writing where its instance's ray enters the
// proxy. Far instances draw the proxy's bounding box instead (PlannedInstance::box_proxy); instances the eye is
// far from cull back faces; fragments behind what was drawn before are dropped (occlusion culling).
#pragma once

#include "pass_support.h"

namespace vxp {

void draw_proxy_prepass(const FrameContext& frame, const PlannedLayer& layer);

}  // namespace vxp
