// The triangle objects of the scene (MeshObject: the `mesh` reference and a mixed scene's triangles) into the
// G-buffer, marked as triangles in the stencil so that smoothing leaves them alone (paper 5.3). Shaders:
// mesh.vert, mesh.frag.
#pragma once

#include "pass_support.h"

namespace vxp {

void draw_meshes(const FrameContext& frame, const Scene& scene, const Camera& camera);

}  // namespace vxp
