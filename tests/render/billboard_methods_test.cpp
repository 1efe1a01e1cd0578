// Every way of drawing billboards (RenderSettings::billboards_via: the paper's geometry shader, point sprites, pulled
// quads, and for the SSBVB its slots) gives the same G-buffer: the same pixels, the same object in each, the same
// depth and normal to the bit, and the same counts. They differ only in how the fragments are produced.
#include <gtest/gtest.h>

#include "render_support.h"
#include "tests/voxelize/analytic_meshes.h"
#include "vxp/runtime/gl_context.h"
#include "vxp/runtime/voxel_object.h"

using namespace vxp;

namespace {

void expect_same_gbuffer(const test::RenderedFrame& a, const test::RenderedFrame& b, const char* what) {
  const FrameImages &x = a.images, &y = b.images;
  ASSERT_EQ(x.pixels(), y.pixels());
  std::size_t covered = 0, differ = 0;
  for (std::size_t i = 0; i < x.pixels(); ++i) {
    covered += x.coverage[i] != 0;
    differ += x.coverage[i] != y.coverage[i] || x.object_id[i] != y.object_id[i] || x.depth[i] != y.depth[i] ||
              x.normal[3 * i] != y.normal[3 * i] || x.normal[3 * i + 1] != y.normal[3 * i + 1] ||
              x.albedo[3 * i] != y.albedo[3 * i];
  }
  EXPECT_GT(covered, x.pixels() / 20) << what;
  EXPECT_EQ(differ, 0u) << what << ": pixels that differ";
  EXPECT_EQ(a.stats.billboards, b.stats.billboards) << what;
  EXPECT_EQ(a.stats.slots_filled, b.stats.slots_filled) << what;
}

test::RenderedFrame render_via(const Scene& scene, RenderSettings settings, const Camera& camera, BillboardsVia via) {
  settings.billboards_via = via;
  return test::render_scene(scene, settings, camera);
}

}  // namespace

// A torus (rays through its hole) and a sphere in front of it: two instances, two layers where they overlap.
TEST(BillboardMethods, SsbvbDrawsTheSameGbufferByGeometryShaderSpritesPulledQuadsAndSlots) {
  GlContext context;
  VoxelObject torus(test::torus_package()), sphere(test::sphere_package());
  Scene scene;
  scene.voxels.push_back(test::instance_of(torus, test::at(0, 0, 0), 1, glm::vec3(1)));
  scene.voxels.push_back(test::instance_of(sphere, test::at(0.6, 0.2, 1.2), 2, glm::vec3(1, 0.5f, 0.5f)));
  const Camera camera = test::looking_at({0.4, 1.6, 4.2}, {0, 0, 0});
  for (bool filled_only : {true, false}) {
    RenderSettings settings = test::test_settings(160, RenderMode::ssbvb);
    settings.draw_filled_slots_only = filled_only;
    const auto gs = render_via(scene, settings, camera, BillboardsVia::geometry_shader);
    EXPECT_GT(gs.stats.billboards, 0u);
    for (BillboardsVia via : {BillboardsVia::sprites, BillboardsVia::pulled, BillboardsVia::slots})
      expect_same_gbuffer(gs, render_via(scene, settings, camera, via),
                          (std::string(to_string(via)) + (filled_only ? ", filled slots" : ", W x H")).c_str());
  }
}

// The points mode (no slots: the geometry shader stands in for them).
TEST(BillboardMethods, PointsDrawTheSameGbufferByGeometryShaderSpritesAndPulledQuads) {
  GlContext context;
  VoxelObject sphere(test::sphere_package());
  Scene scene;
  scene.voxels.push_back(test::instance_of(sphere, test::at(0, 0, 0), 3, glm::vec3(1)));
  const Camera camera = test::looking_at({0.5, 0.8, 3.6}, {0, 0, 0});
  const RenderSettings settings = test::test_settings(128, RenderMode::points);
  const auto gs = render_via(scene, settings, camera, BillboardsVia::geometry_shader);
  for (BillboardsVia via : {BillboardsVia::sprites, BillboardsVia::pulled, BillboardsVia::slots})
    expect_same_gbuffer(gs, render_via(scene, settings, camera, via), to_string(via));
}
