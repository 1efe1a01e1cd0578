// Invariance and determinism: the voxel set depends on the shape, not on where or how large it is, nor on threads.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include "analytic_meshes.h"

namespace vxp::test {
namespace {

VoxelSet voxelize_set(const TriangleSoup& soup, std::uint32_t level) {
  VoxelizeOptions options;
  options.level = level;
  return voxel_set(voxelize(soup, options, "mesh"));
}

TriangleSoup test_shape() { return torus(1.0, 0.35, 64, 32); }

TEST(Invariance, TranslatingByAMillionGivesTheSameVoxelSet) {
  const VoxelSet reference = voxelize_set(test_shape(), 7);
  EXPECT_EQ(voxelize_set(transformed(test_shape(), 1.0, {1e6, -1e6, 1e6}), 7), reference);
}

TEST(Invariance, ScalingBy1eMinus4GivesTheSameVoxelSet) {
  EXPECT_EQ(voxelize_set(transformed(test_shape(), 1e-4, {0, 0, 0}), 7), voxelize_set(test_shape(), 7));
}

TEST(Invariance, ScalingBy1e4GivesTheSameVoxelSet) {
  EXPECT_EQ(voxelize_set(transformed(test_shape(), 1e4, {0, 0, 0}), 7), voxelize_set(test_shape(), 7));
}

// Every attribute of every voxel, for comparison.
std::vector<std::tuple<openvdb::Coord, openvdb::Vec3f, openvdb::Vec3f, openvdb::Vec3f, int>> attributes(
    const VoxelGridSet& g) {
  std::vector<std::tuple<openvdb::Coord, openvdb::Vec3f, openvdb::Vec3f, openvdb::Vec3f, int>> out;
  auto normal = g.normal->getConstAccessor();
  auto uv = g.uv->getConstAccessor();
  auto albedo = g.albedo->getConstAccessor();
  auto material = g.material->getConstAccessor();
  for (auto it = g.surface->cbeginValueOn(); it; ++it) {
    const auto c = it.getCoord();
    out.emplace_back(c, normal.getValue(c), uv.getValue(c), albedo.getValue(c), material.getValue(c));
  }
  return out;
}

TEST(Determinism, OneAndTwoThreadsGiveIdenticalGridsAndAttributes) {
  TriangleSoup soup = test_shape();
  // Give it uvs and two materials so that every attribute grid is really computed.
  for (std::size_t c = 0; c < soup.corners.size(); ++c)
    soup.uvs.push_back({static_cast<float>(soup.corners[c][0]), static_cast<float>(soup.corners[c][1])});
  soup.materials.push_back(Material{"second", {0.1f, 0.9f, 0.2f}, -1});
  for (std::size_t t = 0; t < soup.material.size(); t += 3) soup.material[t] = 1;
  VoxelizeOptions options;
  options.level = 8;
  auto run = [&](int threads) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    return attributes(voxelize(soup, options, "mesh"));
  };
  const auto one = run(1);
  const auto two = run(2);
  ASSERT_EQ(one.size(), two.size());
  EXPECT_TRUE(one == two);
  EXPECT_TRUE(run(2) == two) << "run to run";
}

}  // namespace
}  // namespace vxp::test
