// The proxy's bounding box as the pre-pass of small instances (RenderSettings::box_proxy_pixels_per_triangle):
// the box encloses whatever the proxy encloses, so the filter finds the same first voxel on every ray the proxy
// covers. At the finest level the proxy encloses every voxel, so the frame is the proxy frame; at a coarse level
// the box may let a ray reach a coarse cube that pokes out of the proxy, so it covers at least what the proxy
// frame covers. Checked on a torus (whose box covers its hole, where rays find nothing or what lies behind) and a
// sphere, per instance and batched.
#include <gtest/gtest.h>

#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "render_support.h"
#include "vxp/runtime/gl_context.h"
#include "vxp/runtime/voxel_object.h"

using namespace vxp;

namespace {

using test::at;
using test::instance_of;
using test::looking_at;
using test::sphere_package;
using test::torus_package;

// Tori tilted so that their holes show a sphere behind them, and a sphere partly in front of a torus.
Scene tori_and_spheres(VoxelObject& torus, VoxelObject& sphere) {
  Scene scene;
  for (int i = 0; i < 3; ++i)
    scene.voxels.push_back(
        instance_of(torus, glm::rotate(at(-1.1 + 1.1 * i, 0.1 * i, -0.5 * i), 0.4 + 0.5 * i, glm::dvec3(1, 0.2, 0)),
                    1 + i, glm::vec3(1, 0.7f, 0.5f)));
  scene.voxels.push_back(instance_of(sphere, at(0, 0, -2.5, 0.9), 10));
  scene.voxels.push_back(instance_of(sphere, at(1.3, -0.5, 0.6, 0.4), 11, glm::vec3(0.5f, 1, 0.6f)));
  return scene;
}

test::RenderedFrame render(const Scene& scene, RenderSettings settings, bool box, bool batched) {
  settings.box_proxy_pixels_per_triangle = box ? 1e9f : 0.0f;  // every instance's box, or never
  settings.batch_instances = batched;
  return test::render_scene(scene, settings, looking_at({0.3, 0.4, 4.2}, {0, 0, -0.8}));
}

}  // namespace

TEST(BoxProxy, FinestLevelFrameEqualsTheProxyFrame) {
  GlContext context;
  VoxelObject torus(torus_package()), sphere(sphere_package());
  const Scene scene = tori_and_spheres(torus, sphere);
  const RenderSettings settings = test::test_settings(160, RenderMode::ssbvb, 7);
  for (bool batched : {false, true}) {
    SCOPED_TRACE(batched ? "batched" : "per instance");
    const test::RenderedFrame proxy = render(scene, settings, false, batched);
    const test::RenderedFrame box = render(scene, settings, true, batched);
    EXPECT_EQ(proxy.stats.instances_box_proxy, 0);
    EXPECT_EQ(box.stats.instances_box_proxy, 5);
    std::size_t covered = 0, id_mismatches = 0, depth_mismatches = 0;
    for (std::size_t i = 0; i < proxy.images.pixels(); ++i) {
      covered += proxy.images.coverage[i] != 0;
      id_mismatches += proxy.images.object_id[i] != box.images.object_id[i];
      if (proxy.images.coverage[i] && box.images.coverage[i])
        depth_mismatches += std::abs(proxy.images.depth[i] - box.images.depth[i]) > 1e-3f * proxy.images.depth[i];
    }
    EXPECT_GT(covered, proxy.images.pixels() / 5) << "the scene fills the frame";
    // With the tight proxies of each level, this frame once differed at one pixel (94, 87): the pre-pass dropped a
    // back face hidden behind what was drawn, and a nearer back face of the concave proxy ended the march before a
    // voxel in front (proxy_prepass.frag now moves such faces to the drawn depth instead).
    EXPECT_EQ(id_mismatches, 0u) << "pixels whose object id differs";
    EXPECT_EQ(depth_mismatches, 0u) << "pixels whose depth differs";
    // The box's front faces lie nearer than the proxy's, so the pre-pass's occlusion test drops fewer pixels:
    // rays there find voxels that the depth test then hides.
    EXPECT_GE(box.stats.billboards, proxy.stats.billboards);
    // The box starts rays farther from the surface and sends rays through the tori's holes: more steps.
    EXPECT_GT(box.stats.mean_steps * box.stats.slots_filled, proxy.stats.mean_steps * proxy.stats.slots_filled);
  }
}

TEST(BoxProxy, CoarseLevelFrameCoversWhatTheBoxFrameCovers) {
  GlContext context;
  VoxelObject torus(torus_package()), sphere(sphere_package());
  const Scene scene = tori_and_spheres(torus, sphere);
  const RenderSettings settings = test::test_settings(160, RenderMode::ssbvb, 4);
  // A level-4 cell in pixels at the nearest torus (3 units from the eye, 40 degrees over 160 pixels).
  const int rim = static_cast<int>(std::ceil(test::cell_size(torus_package(), 4) / (2 * 3 * std::tan(0.349)) * 160));
  ASSERT_GT(rim, 2);
  ASSERT_LT(rim, 20);
  for (bool batched : {false, true}) {
    SCOPED_TRACE(batched ? "batched" : "per instance");
    const test::RenderedFrame proxy = render(scene, settings, false, batched);
    const test::RenderedFrame box = render(scene, settings, true, batched);
    const FrameImages &p = proxy.images, &b = box.images;
    std::size_t covered = 0, lost = 0, gained = 0, far_gained = 0;
    for (int y = 0; y < p.height; ++y)
      for (int x = 0; x < p.width; ++x) {
        const std::size_t i = std::size_t(y) * p.width + x;
        covered += p.coverage[i] != 0;
        lost += p.coverage[i] && !b.coverage[i];
        if (p.coverage[i] || !b.coverage[i]) continue;
        ++gained;
        bool near_covered = false;
        for (int dy = -rim; dy <= rim && !near_covered; ++dy)
          for (int dx = -rim; dx <= rim && !near_covered; ++dx) {
            const int u = x + dx, v = y + dy;
            near_covered = u >= 0 && v >= 0 && u < p.width && v < p.height && p.coverage[std::size_t(v) * p.width + u];
          }
        far_gained += !near_covered;
      }
    EXPECT_GT(covered, p.pixels() / 5);
    EXPECT_EQ(lost, 0u) << "pixels the proxy frame covers and the box frame does not";
    // Level 4's own proxy encloses level 4's cubes (before each level had one, the whole object's proxy cut their
    // corners off and the box frame covered more, within a cube's width): the box adds nothing.
    EXPECT_EQ(gained, 0u) << "pixels of level 4's cubes outside level 4's proxy";
    EXPECT_EQ(far_gained, 0u) << "pixels the box frame adds farther than " << rim << " pixels from the proxy frame's";
  }
}

// The default threshold: an instance far enough that its screen rectangle has fewer pixels than its proxy has
// triangles draws the box; a near one its proxy.
TEST(BoxProxy, ChosenByScreenAreaAgainstProxyTriangles) {
  GlContext context;
  VoxelObject sphere(sphere_package());
  const std::uint32_t triangles = sphere.proxy(/*level*/ 0, /*per_level*/ false).triangle_count();
  ASSERT_GT(triangles, 100u);
  Scene near, far;
  near.voxels.push_back(instance_of(sphere, at(0, 0, 0), 1));
  far.voxels.push_back(instance_of(sphere, at(0, 0, -60), 1));
  const RenderSettings settings = test::test_settings(160, RenderMode::ssbvb);
  const Camera camera = looking_at({0, 0, 4}, {0, 0, 0});
  const test::RenderedFrame n = test::render_scene(near, settings, camera),
                            f = test::render_scene(far, settings, camera);
  EXPECT_EQ(n.stats.instances_box_proxy, 0) << "a sphere filling half the frame: " << triangles << " triangles";
  EXPECT_EQ(f.stats.instances_box_proxy, 1) << "a sphere a few pixels wide";
  EXPECT_GT(f.stats.slots_filled, 0u) << "and still drawn";
  RenderSettings points = settings;
  points.mode = RenderMode::points;
  EXPECT_EQ(test::render_scene(far, points, camera).stats.instances_box_proxy, 0) << "points mode has no pre-pass";
}
