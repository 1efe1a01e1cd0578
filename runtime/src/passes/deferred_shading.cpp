#include "deferred_shading.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <glm/geometric.hpp>

#include "vxp/runtime/gl_check.h"

namespace vxp {

namespace {
glm::vec3 srgb_to_linear(glm::vec3 c) {
  for (int i = 0; i < 3; ++i) c[i] = c[i] <= 0.04045f ? c[i] / 12.92f : std::pow((c[i] + 0.055f) / 1.055f, 2.4f);
  return c;
}
}  // namespace

void draw_deferred_shading(const FrameContext& frame) {
  const ShaderProgram& p = frame.programs.get({"fullscreen.vert", "deferred_shading.frag"});
  const RenderSettings& settings = frame.settings;
  const FrameTargets& t = frame.targets;
  frame.timer.begin("shade");
  glDisable(GL_STENCIL_TEST);
  glDisable(GL_DEPTH_TEST);
  glBindFramebuffer(GL_FRAMEBUFFER, t.shade_fbo);
  p.use();
  const int lights = static_cast<int>(std::min<std::size_t>(settings.lights.size(), kMaxLights));
  glUniform1i(p.uniform("light_count"), lights);
  for (int i = 0; i < lights; ++i) {
    char direction[32], colour[32];
    std::snprintf(direction, sizeof direction, "light_direction[%d]", i);
    std::snprintf(colour, sizeof colour, "light_colour[%d]", i);
    set_uniform(p, direction, glm::normalize(settings.lights[i].direction));
    set_uniform(p, colour, settings.lights[i].colour);
  }
  set_uniform(p, "ambient", settings.ambient);
  glUniform1i(p.uniform("blinn_phong"), settings.blinn_phong);
  set_uniform(p, "specular", 0.25f);
  set_uniform(p, "shininess", 40.0f);
  set_uniform(p, "background", srgb_to_linear(settings.background));
  glBindTextureUnit(UNIT_GBUFFER_FIRST, t.albedo);
  glBindTextureUnit(UNIT_GBUFFER_POSITION, t.position);
  glBindTextureUnit(UNIT_GBUFFER_FIRST + 2, t.smoothed);
  glBindVertexArray(t.empty_vertex_array);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  frame.timer.end();
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  check_gl("shading pass");
}

}  // namespace vxp
