#include "mesh_pass.h"

#include <epoxy/gl.h>

#include "vxp/runtime/gl_check.h"
#include "vxp/runtime/mesh_object.h"

namespace vxp {

void draw_meshes(const FrameContext& frame, const Scene& scene, const Camera& camera) {
  if (scene.meshes.empty()) return;
  const ShaderProgram& p = frame.programs.get({"mesh.vert", "mesh.frag"});
  const FrameTargets& t = frame.targets;
  frame.timer.begin("mesh");
  glBindFramebuffer(GL_FRAMEBUFFER, t.gbuffer_fbo);
  glStencilFunc(GL_ALWAYS, kStencilTriangle, 0xFF);
  p.use();
  const double aspect = double(t.width) / t.height;
  for (std::size_t i = 0; i < scene.meshes.size(); ++i) {
    const ObjectMatrices m = object_matrices(camera, frame.plan.depth, aspect, scene.meshes[i]->model());
    set_object_uniforms(p, m, t.width, t.height);
    glUniform1ui(p.uniform("object_id"), scene.mesh_id_base + static_cast<std::uint32_t>(i));
    glUniform1ui(p.uniform("material_base"), frame.materials.base_of(scene.meshes[i]));
    scene.meshes[i]->draw(p);
  }
  frame.timer.end();
  check_gl("mesh pass");
}

}  // namespace vxp
