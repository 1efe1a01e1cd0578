#include "vxp/runtime/camera.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/trigonometric.hpp>
#include <vector>

#include "vxp/formats/error.h"

namespace vxp {

Camera orbit_camera(const Sphere& around, double yaw_degrees, double pitch_degrees, double distance_radii,
                    double fov_y_degrees) {
  const double fit = 1.05 / std::sin(glm::radians(fov_y_degrees) / 2);
  const double distance = around.radius * (distance_radii > 0 ? distance_radii : fit);
  const double yaw = glm::radians(yaw_degrees), pitch = glm::radians(std::clamp(pitch_degrees, -90.0, 90.0));
  const glm::dvec3 direction{std::cos(pitch) * std::sin(yaw), std::sin(pitch), std::cos(pitch) * std::cos(yaw)};
  Camera camera;
  camera.target = around.centre;
  camera.eye = around.centre + direction * distance;
  camera.fov_y_degrees = fov_y_degrees;
  // Looking straight down or up, +Y is the view direction itself: take the yaw's forward as up instead.
  if (std::abs(pitch_degrees) >= 89.999)
    camera.up = glm::dvec3{-std::sin(yaw), 0, -std::cos(yaw)} * (pitch_degrees > 0 ? 1.0 : -1.0);
  return camera;
}

Sphere enclose(const Sphere& a, const Sphere& b) {
  const double d = glm::length(b.centre - a.centre);
  if (d + b.radius <= a.radius) return a;
  if (d + a.radius <= b.radius) return b;
  const double radius = (d + a.radius + b.radius) / 2;
  return {a.centre + (b.centre - a.centre) * ((radius - a.radius) / d), radius};
}

DepthRange depth_range_for(const Camera& camera, const Sphere& scene) {
  const double distance = glm::length(scene.centre - camera.eye);
  DepthRange range;
  range.far_plane = std::max(distance + scene.radius * 1.05, 1e-6);
  // With reversed-Z float depth (projection_matrix) the relative depth precision is the same at every distance
  // whatever the near plane, so the near plane need not be far from the eye to keep the far side exact: a camera
  // inside the scene gets one kNearFraction of the far distance, which keeps a box 2 units away visible in a
  // frame that reaches 1e6 away.
  range.near_plane = std::max(distance - scene.radius * 1.05, range.far_plane * kNearFraction);
  return range;
}

glm::dmat4 view_rotation(const Camera& camera) {
  return glm::lookAt(glm::dvec3(0), camera.target - camera.eye, camera.up);
}

glm::dmat4 projection_matrix(const Camera& camera, const DepthRange& depth, double aspect) {
  // Reversed Z, far plane at infinity (for glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE)): clip z = near,
  // clip w = -view z, so window depth = near / view depth, one division and no cancellation; a float keeps 24
  // bits of it at any distance (standard [-1,1] depth keeps next to nothing of far objects at a 1e5 ratio).
  const double cot_half = 1 / std::tan(glm::radians(camera.fov_y_degrees) / 2);
  glm::dmat4 p(0.0);  // column-major: p[column][row]
  p[0][0] = cot_half / aspect;
  p[1][1] = cot_half;
  p[2][3] = -1;
  p[3][2] = depth.near_plane;
  return p;
}

ObjectMatrices object_matrices(const Camera& camera, const DepthRange& depth, double aspect, const glm::dmat4& model) {
  const glm::dmat4 model_view = view_rotation(camera) * glm::translate(glm::dmat4(1), -camera.eye) * model;
  const glm::dmat4 projection = projection_matrix(camera, depth, aspect);
  ObjectMatrices m;
  m.model_view = glm::mat4(model_view);
  m.projection = glm::mat4(projection);
  m.view_to_object = glm::mat3(glm::inverse(glm::dmat3(model_view)));
  const double tan_half = std::tan(glm::radians(camera.fov_y_degrees) / 2);
  m.frustum_tan = glm::vec2(float(tan_half * aspect), float(tan_half));
  m.far_plane = static_cast<float>(depth.far_plane);
  m.normal_to_view = glm::mat3(glm::inverseTranspose(glm::dmat3(model_view)));
  m.camera_object = glm::vec3(glm::dvec3(glm::inverse(model) * glm::dvec4(camera.eye, 1)));
  m.ray_t_near = static_cast<float>(depth.near_plane / depth.far_plane);
  return m;
}

}  // namespace vxp
