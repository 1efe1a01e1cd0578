// A triangle object: the `mesh` mode's reference (the source triangles of a package) and the triangle objects
// of a mixed scene. Drawn into the same G-buffer as voxels, marked as triangles in the stencil so that the
// voxel smoothing never touches it (paper 5.3).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <glm/mat4x4.hpp>

#include "vxp/runtime/camera.h"

namespace vxp {

struct MeshData {
  std::vector<std::array<double, 3>> corners;  // 3 per triangle, object coordinates
  std::vector<std::array<float, 3>> colours;   // linear RGB, 3 per triangle, or empty (grey)
  std::vector<std::array<float, 3>> normals;   // unit, 3 per triangle (the source file's own), or empty (welded)
};

class MeshObject {
 public:
  // Uploads the triangles with the mesh's own normals where it has them (what the file says: a faceted file stays
  // faceted), else with smooth normals: corners at the same position are welded and their normals averaged
  // weighted by the corner angle, so the reference shades as the surface it samples. Corners are
  // stored relative to the bounds centre (floats stay precise far from the origin). Needs a current context.
  explicit MeshObject(const MeshData& mesh, const glm::dmat4& placement = glm::dmat4(1));
  ~MeshObject();
  MeshObject(const MeshObject&) = delete;
  MeshObject& operator=(const MeshObject&) = delete;

  const glm::dmat4& model() const { return model_; }  // stored coordinates -> world
  void set_placement(const glm::dmat4& placement);    // moves it (the triangles stay on the GPU)
  Sphere bounds() const { return bounds_; }           // world
  std::uint64_t triangle_count() const { return triangles_; }
  std::uint64_t gpu_bytes() const { return bytes_; }
  void draw() const;

 private:
  glm::dmat4 model_;
  Sphere bounds_;
  glm::dvec3 centre_{0}, corner_{0};  // of the triangles' bounds, mesh coordinates
  std::uint64_t triangles_ = 0;
  std::uint64_t bytes_ = 0;
  unsigned vertex_array_ = 0, buffer_ = 0;
};

}  // namespace vxp
