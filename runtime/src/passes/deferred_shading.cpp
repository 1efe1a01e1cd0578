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
// As deferred_shading.frag encodes: the background pixels the clear writes are those it would write.
float linear_to_srgb(float c) {
  c = std::clamp(c, 0.0f, 1.0f);
  return c <= 0.0031308f ? c * 12.92f : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
}
}  // namespace

void draw_deferred_shading(const FrameContext& frame) {
  const ShaderProgram& p = frame.programs.get({"tile_quad.vert", "deferred_shading.frag"});
  const RenderSettings& settings = frame.settings;
  const FrameTargets& t = frame.targets;
  frame.timer.begin("shade");
  glDisable(GL_STENCIL_TEST);
  glDisable(GL_DEPTH_TEST);
  glBindFramebuffer(GL_FRAMEBUFFER, t.shade_fbo);
  // The background everywhere, then the tiles the G-buffer got anything in (tile_quad.vert).
  const glm::vec3 background = srgb_to_linear(settings.background);
  const float clear[4] = {linear_to_srgb(background.r), linear_to_srgb(background.g), linear_to_srgb(background.b),
                          0.0f};
  glClearNamedFramebufferfv(t.shade_fbo, GL_COLOR, 0, clear);
  p.use();
  glUniform2i(p.uniform("screen_size"), t.width, t.height);
  glUniform1i(p.uniform("tiles_per_row"), t.tiles_x);
  glUniform1i(p.uniform("tile_list"), 0);
  glUniform1i(p.uniform("marks"), 0);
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
  glBindTextureUnit(UNIT_GBUFFER_THIRD, t.smoothed);
  glBindTextureUnit(UNIT_GBUFFER_MATERIAL, t.material);
  glBindVertexArray(t.empty_vertex_array);
  glDrawArraysInstanced(GL_TRIANGLES, 0, 6, t.tiles_x * t.tiles_y);
  frame.timer.end();
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  check_gl("shading pass");
}

}  // namespace vxp
