// The voxel normals come from the file's own normals where it has them (issue 24), as the mesh reference draws
// them: on a faceted low-poly sphere (80 flat faces) whose file normals are the facets' the voxels follow the
// facets, and on the same triangles with smooth (radial) file normals they follow the smooth surface instead. Soups
// built here (import of NORMAL, vn and nx ny nz is tested in file_normals_test.cpp).
#include <gtest/gtest.h>

#include <cmath>

#include <glm/geometric.hpp>

#include "analytic_meshes.h"
#include "test_support.h"

namespace vxp::test {
namespace {

constexpr double kDegrees = 180.0 / 3.14159265358979323846;

glm::dvec3 corner(const TriangleSoup& soup, std::size_t i) {
  return {soup.corners[i][0], soup.corners[i][1], soup.corners[i][2]};
}
glm::dvec3 facet_normal(const TriangleSoup& soup, std::size_t t) {
  const glm::dvec3 a = corner(soup, 3 * t), b = corner(soup, 3 * t + 1), c = corner(soup, 3 * t + 2);
  return glm::normalize(glm::cross(b - a, c - a));
}

// The facet the ray from the centre (the origin) through `p` leaves the convex sphere by: the nearest face plane.
std::size_t facet_towards(const TriangleSoup& soup, const glm::dvec3& p) {
  std::size_t best = 0;
  double best_t = INFINITY;
  for (std::size_t t = 0; t < soup.triangle_count(); ++t) {
    const glm::dvec3 n = facet_normal(soup, t);
    const double along = glm::dot(n, p);
    if (along <= 0) continue;
    const double hit = glm::dot(n, corner(soup, 3 * t)) / along;
    if (hit < best_t) {
      best_t = hit;
      best = t;
    }
  }
  return best;
}

struct NormalAngles {
  double to_facet = 0, to_radial = 0;  // mean angle, degrees, over the voxels
  std::size_t voxels = 0;
};

NormalAngles voxel_normal_angles(const TriangleSoup& soup) {
  VoxelizeOptions options;
  options.level = 6;
  const VoxelGridSet grids = voxelize(soup, options, "sphere");
  auto normals = grids.normal->getConstAccessor();
  NormalAngles out;
  for (auto it = grids.surface->cbeginValueOn(); it; ++it) {
    const openvdb::Coord c = it.getCoord();
    const auto centre = grids.grid.voxel_to_object({c.x() + 0.5, c.y() + 0.5, c.z() + 0.5});
    const glm::dvec3 p(centre[0], centre[1], centre[2]);
    const openvdb::Vec3f v = normals.getValue(c);
    const glm::dvec3 n = glm::normalize(glm::dvec3(v.x(), v.y(), v.z()));
    out.to_facet += std::acos(std::clamp(glm::dot(n, facet_normal(soup, facet_towards(soup, p))), -1.0, 1.0));
    out.to_radial += std::acos(std::clamp(glm::dot(n, glm::normalize(p)), -1.0, 1.0));
    ++out.voxels;
  }
  out.to_facet *= kDegrees / double(out.voxels);
  out.to_radial *= kDegrees / double(out.voxels);
  return out;
}

TEST(VoxelNormals, FacetedFileNormalsGiveFacetedVoxels) {
  TriangleSoup sphere = icosphere({0, 0, 0}, 1.0, 1);
  ASSERT_EQ(sphere.triangle_count(), 80u);
  for (std::size_t t = 0; t < sphere.triangle_count(); ++t) {
    const glm::dvec3 n = facet_normal(sphere, t);
    for (int k = 0; k < 3; ++k) sphere.normals.push_back({float(n.x), float(n.y), float(n.z)});
  }
  const NormalAngles a = voxel_normal_angles(sphere);
  std::printf("faceted normals: %zu voxels, mean %.2f degrees from their facet, %.2f from the radial direction\n",
              a.voxels, a.to_facet, a.to_radial);
  EXPECT_LT(a.to_facet, 2.0);
  EXPECT_GT(a.to_radial, 5.0);
}

TEST(VoxelNormals, SmoothFileNormalsOnTheSameFacetsGiveSmoothVoxels) {
  TriangleSoup sphere = icosphere({0, 0, 0}, 1.0, 1);
  for (std::size_t i = 0; i < sphere.corners.size(); ++i) {
    const glm::dvec3 n = glm::normalize(corner(sphere, i));
    sphere.normals.push_back({float(n.x), float(n.y), float(n.z)});
  }
  const NormalAngles a = voxel_normal_angles(sphere);
  std::printf("smooth normals: %zu voxels, mean %.2f degrees from their facet, %.2f from the radial direction\n",
              a.voxels, a.to_facet, a.to_radial);
  EXPECT_LT(a.to_radial, 2.5);
  EXPECT_GT(a.to_facet, 5.0);
}

}  // namespace
}  // namespace vxp::test
