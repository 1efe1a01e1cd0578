// The camera of a frame and the matrices every pass uses, computed on the CPU in double precision.
//
// World coordinates may be large (an object 1e5 units from the origin); floats near 1e5 have a spacing of
// ~0.008, coarser than a voxel. So the GPU never sees a world position: every matrix is camera-relative
// (the eye is the origin of view space) and composed with the object's model matrix in double before it
// is rounded to float. An object then renders the same wherever it is, given the same relative camera.
#pragma once

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <string>

namespace vxp {

struct Camera {
  glm::dvec3 eye{0, 0, 3};
  glm::dvec3 target{0, 0, 0};
  glm::dvec3 up{0, 1, 0};
  double fov_y_degrees = 40;  // vertical field of view
};

// A bounding sphere in world coordinates.
struct Sphere {
  glm::dvec3 centre{0};
  double radius = 1;
};

// The smallest sphere around both.
Sphere enclose(const Sphere& a, const Sphere& b);

// A camera on a sphere around `around`: yaw about +Y (0 looks along -Z, from +Z), pitch up from the XZ plane,
// at `distance_radii` bounding radii from the centre, or, when 0, at the distance where the sphere just fits
// the vertical field of view with a 5% margin. Pitch ±90 looks straight down or up (up becomes -Z / +Z).
Camera orbit_camera(const Sphere& around, double yaw_degrees, double pitch_degrees, double distance_radii = 0,
                    double fov_y_degrees = 40);

// Near and far planes around `scene`; the camera may be inside. The far plane is where the pixel rays end (t = 1
// in pixel_ray.glsl) and encloses the scene; the near plane lies in front of it, and where the camera is inside the
// scene at kNearFraction of the far distance: reversed-Z float depth is as precise at 1e7 times the near distance
// as at the near plane, so one depth buffer holds a frame from 2 to 1e6 units exactly.
struct DepthRange {
  double near_plane = 0.01;
  double far_plane = 100;
};
inline constexpr double kNearFraction = 1e-7;
DepthRange depth_range_for(const Camera& camera, const Sphere& scene);

// The matrices of one object in one frame. `model` maps the object's own coordinates (normalized [-1,1]^3
// for a voxel object) to world coordinates.
struct ObjectMatrices {
  glm::mat4 model_view;      // object -> camera-relative view space
  glm::mat4 projection;      // view -> clip (projection_matrix: reversed Z)
  glm::mat3 view_to_object;  // inverse of model_view's upper 3x3, computed in double
  glm::vec2 frustum_tan;     // tan(fov_y / 2) * aspect, tan(fov_y / 2)
  float far_plane = 0;       // view-space distance of the far plane
  glm::mat3 normal_to_view;  // inverse transpose of model_view's upper 3x3
  glm::vec3 camera_object;   // the eye in object coordinates
  float ray_t_near = 0;      // along eye -> far-plane rays: near_plane / far_plane
};

ObjectMatrices object_matrices(const Camera& camera, const DepthRange& depth, double aspect, const glm::dmat4& model);

// The camera-relative view matrix (rotation only, eye at the origin) and the projection, in double.
// The projection is reversed-Z with the far plane at infinity, for glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE),
// a 32-bit float depth buffer cleared to 0 and GL_GREATER: window depth = near_plane / view depth (1 at the near
// plane, falling towards 0), the same relative precision (2^-24) at every distance.
glm::dmat4 view_rotation(const Camera& camera);
glm::dmat4 projection_matrix(const Camera& camera, const DepthRange& depth, double aspect);

}  // namespace vxp
