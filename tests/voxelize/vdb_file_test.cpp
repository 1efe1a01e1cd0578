// The .vdb file between stages: what is written is read back, with the grid transform exact.
#include <gtest/gtest.h>

#include <openvdb/io/File.h>

#include <fstream>

#include "analytic_meshes.h"
#include "test_support.h"
#include "vxp/formats/error.h"

namespace vxp::test {
namespace {

VoxelGridSet sample_grids() {
  TriangleSoup soup = torus(1.0, 0.3, 32, 16);
  for (std::size_t c = 0; c < soup.corners.size(); ++c) soup.uvs.push_back({float(c % 7) / 7, float(c % 5) / 5});
  VoxelizeOptions options;
  options.level = 6;
  return voxelize(soup, options, "torus.obj");
}

TEST(VdbFile, WhatIsWrittenIsReadBackWithTheGridTransformExact) {
  const auto path = scratch_dir() / "torus.vdb";
  const VoxelGridSet written = sample_grids();
  write_voxel_vdb(path, written);
  const VoxelGridSet read = read_voxel_vdb(path);
  EXPECT_EQ(read.grid.finest_level, 6u);
  EXPECT_EQ(read.grid.origin, written.grid.origin);  // bit for bit
  EXPECT_EQ(read.grid.voxel_size, written.grid.voxel_size);
  EXPECT_EQ(read.source, "torus.obj");
  EXPECT_EQ(read.bounds_min, written.bounds_min);
  EXPECT_EQ(read.surface->activeVoxelCount(), written.surface->activeVoxelCount());
  EXPECT_EQ(voxel_set(read), voxel_set(written));
  auto uv_w = written.uv->getConstAccessor();
  auto uv_r = read.uv->getConstAccessor();
  for (auto it = written.surface->cbeginValueOn(); it; ++it)
    ASSERT_EQ(uv_w.getValue(it.getCoord()), uv_r.getValue(it.getCoord()));
}

TEST(VdbFile, EachGridMapsVoxelIndexToTheObjectSpaceCentreOfThatVoxel) {
  const auto path = scratch_dir() / "torus.vdb";
  write_voxel_vdb(path, sample_grids());
  const VoxelGridSet read = read_voxel_vdb(path);
  const GridTransform& g = read.grid;
  for (const auto& grid : {openvdb::GridBase::Ptr(read.surface), openvdb::GridBase::Ptr(read.normal),
                           openvdb::GridBase::Ptr(read.albedo)}) {
    const openvdb::Vec3d world = grid->indexToWorld(openvdb::Vec3d(3, 4, 5));
    EXPECT_NEAR(world.x(), g.origin[0] + 3.5 * g.voxel_size, 1e-12);
    EXPECT_NEAR(world.y(), g.origin[1] + 4.5 * g.voxel_size, 1e-12);
    EXPECT_NEAR(world.z(), g.origin[2] + 5.5 * g.voxel_size, 1e-12);
  }
}

TEST(VdbFile, UniformAttributesAreBackgroundValuesReadAtEveryVoxel) {
  VoxelizeOptions options;
  options.level = 5;
  TriangleSoup soup = box({0, 0, 0}, {1, 1, 1});
  soup.materials[0].base_color_factor = {0.25f, 0.5f, 0.75f};
  const auto path = scratch_dir() / "box.vdb";
  write_voxel_vdb(path, voxelize(soup, options, "box"));
  const VoxelGridSet read = read_voxel_vdb(path);
  EXPECT_EQ(read.albedo->activeVoxelCount(), 0u);
  const auto a = read.albedo->getConstAccessor().getValue(read.surface->cbeginValueOn().getCoord());
  EXPECT_EQ(a, openvdb::Vec3f(0.25f, 0.5f, 0.75f));
  EXPECT_EQ(read.material->getConstAccessor().getValue(read.surface->cbeginValueOn().getCoord()), 0);
}

TEST(VdbFile, AFileWithoutTheNormalGridIsAnErrorNamingTheGrid) {
  openvdb::initialize();
  const auto path = scratch_dir() / "partial.vdb";
  auto surface = openvdb::MaskGrid::create(false);
  surface->setName("surface");
  openvdb::io::File(path.string()).write({surface});
  try {
    read_voxel_vdb(path);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::bad_input);
    EXPECT_NE(std::string(e.what()).find("grid 'normal'"), std::string::npos) << e.what();
  }
}

TEST(VdbFile, AFileThatIsNotOpenVdbIsAnError) {
  const auto path = scratch_dir() / "junk.vdb";
  std::ofstream(path) << "not a vdb";
  try {
    read_voxel_vdb(path);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::bad_input);
    EXPECT_NE(std::string(e.what()).find("junk.vdb"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vxp::test
