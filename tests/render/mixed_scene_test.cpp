// A triangle mesh beside a voxel object in one frame (paper 5.3): the stencil keeps the voxel smoothing off
// the triangles, so their pixels are bit for bit the same with smoothing on and off, while voxel pixels change.
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "render_support.h"
#include "tests/voxelize/analytic_meshes.h"
#include "tools/render/reference_mesh.h"
#include "vxp/runtime/gl_context.h"
#include "vxp/runtime/voxel_object.h"

using namespace vxp;

TEST(MixedScene, SmoothingChangesVoxelPixelsAndLeavesTrianglePixelsBitIdentical) {
  const TriangleSoup sphere = test::icosphere({0, 0, 0}, 1.0, 5);
  const auto package = test::converted_package("icosphere-centred", sphere, 7);
  GlContext context;
  VoxelObject voxels(package);
  // A box of triangles to the right of the voxel sphere, overlapping it on screen.
  const MeshObject box(
      reference_mesh_of(test::box({0.6, -0.8, -0.5}, {2.0, 0.8, 0.9}, test::rotation_xyz(0.3, 0.5, 0.1))));
  Scene scene;
  scene.voxels.push_back(&voxels);
  scene.meshes.push_back(&box);
  const Camera camera = orbit_camera({{0.7, 0, 0}, 2.0}, 15, 10, 1.8);

  RenderSettings settings = test::test_settings(160, RenderMode::ssbvb, 7);
  settings.smoothing = true;
  Renderer smooth(settings);
  smooth.render(scene, camera);
  const FrameImages on = smooth.read_back();
  settings.smoothing = false;
  Renderer flat(settings);
  flat.render(scene, camera);
  const FrameImages off = flat.read_back();

  ASSERT_EQ(on.coverage, off.coverage);
  std::size_t triangles = 0, voxel_pixels = 0, voxel_changed = 0;
  for (std::size_t i = 0; i < on.pixels(); ++i) {
    if (on.coverage[i] == 1) {
      ++triangles;
      for (int k = 0; k < 4; ++k) ASSERT_EQ(on.colour[4 * i + k], off.colour[4 * i + k]) << "triangle pixel " << i;
      for (int k = 0; k < 3; ++k) ASSERT_EQ(on.normal[3 * i + k], off.normal[3 * i + k]) << "triangle pixel " << i;
    } else if (on.coverage[i] == 2) {
      ++voxel_pixels;
      bool changed = false;
      for (int k = 0; k < 3; ++k) changed |= on.normal[3 * i + k] != off.normal[3 * i + k];
      voxel_changed += changed;
    }
  }
  EXPECT_GT(triangles, 2000u);
  EXPECT_GT(voxel_pixels, 2000u);
  EXPECT_GT(voxel_changed, voxel_pixels / 2) << "smoothing should move most voxel normals";
}
