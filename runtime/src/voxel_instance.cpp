// A voxel instance's placement (renderer.h VoxelInstance): its object's placement composed with its own.
#include <algorithm>

#include <glm/geometric.hpp>

#include "vxp/runtime/renderer.h"
#include "vxp/runtime/voxel_object.h"

namespace vxp {

namespace {
double largest_scale(const glm::dmat4& m) {
  return std::max({glm::length(glm::dvec3(m[0])), glm::length(glm::dvec3(m[1])), glm::length(glm::dvec3(m[2]))});
}
Sphere transformed(const glm::dmat4& m, const Sphere& s) {
  return {glm::dvec3(m * glm::dvec4(s.centre, 1)), s.radius * largest_scale(m)};
}
}  // namespace

glm::dmat4 VoxelInstance::model() const { return transform * object->model(); }
Sphere VoxelInstance::source_bounds() const { return transformed(transform, object->source_bounds()); }
Sphere VoxelInstance::grid_bounds() const { return transformed(transform, object->grid_bounds()); }
double VoxelInstance::cell_size_world(std::uint32_t level) const {
  return object->cell_size_world(level) * largest_scale(transform);
}

}  // namespace vxp
