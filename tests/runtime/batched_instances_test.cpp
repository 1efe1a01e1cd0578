// Batched SSBVB passes (issue 7): a frame drawn with one pre-pass, filter dispatch and billboard draw per layer,
// package and level equals the frame drawn with one set of passes per instance (RenderSettings::batch_instances
// off, the reference): the same object id in every pixel, the same depth and colour, the same counters.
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

using Frame = test::RenderedFrame;

Frame render(const Scene& scene, RenderSettings settings, const Camera& camera, bool batched) {
  settings.batch_instances = batched;
  return test::render_scene(scene, settings, camera);
}

// The batched frame against the per-instance one: ids per pixel identical, depth within a thousandth of the
// depth (float rounding of the same arithmetic), colour within 2 of 255, the instance counters equal.
void expect_same_frame(const Frame& batched, const Frame& reference) {
  const FrameImages& a = batched.images;
  const FrameImages& b = reference.images;
  ASSERT_EQ(a.pixels(), b.pixels());
  std::size_t id_mismatches = 0, depth_mismatches = 0, colour_mismatches = 0, covered = 0;
  for (std::size_t i = 0; i < a.pixels(); ++i) {
    id_mismatches += a.object_id[i] != b.object_id[i];
    covered += b.coverage[i] != 0;
    if (a.coverage[i] && b.coverage[i])
      depth_mismatches += std::abs(a.depth[i] - b.depth[i]) > 1e-3f * std::max(b.depth[i], 1.0f);
    for (int k = 0; k < 4; ++k) colour_mismatches += std::abs(int(a.colour[4 * i + k]) - int(b.colour[4 * i + k])) > 2;
  }
  EXPECT_GT(covered, a.pixels() / 10) << "the scene fills the frame";
  EXPECT_EQ(id_mismatches, 0u) << "pixels whose object id differs";
  EXPECT_EQ(depth_mismatches, 0u) << "pixels whose depth differs";
  EXPECT_EQ(colour_mismatches, 0u) << "colour channels that differ by more than 2";
  EXPECT_EQ(batched.stats.instances_drawn, reference.stats.instances_drawn);
  EXPECT_EQ(batched.stats.instances_culled, reference.stats.instances_culled);
  EXPECT_EQ(batched.stats.instances_skipped, reference.stats.instances_skipped);
  EXPECT_EQ(batched.stats.instances_occluded, reference.stats.instances_occluded);
  EXPECT_EQ(batched.stats.instances_per_level, reference.stats.instances_per_level);
  EXPECT_EQ(batched.stats.slots_filled, reference.stats.slots_filled) << "the same rays marched";
  EXPECT_EQ(batched.stats.billboards, reference.stats.billboards);
  EXPECT_EQ(batched.stats.pages_resident, reference.stats.pages_resident);
  EXPECT_GT(batched.stats.batch_groups, 0);
  EXPECT_EQ(reference.stats.batch_groups, reference.stats.instances_drawn) << "the reference drew an instance a group";
}

}  // namespace

// A grid of two packages (spheres and tori) seen at a grazing angle: rectangles and proxies overlap deeply, the
// tori's holes show the instances behind them, the levels vary with distance, some instances are off screen.
TEST(BatchedInstances, OverlappingGridEqualsPerInstancePasses) {
  GlContext context;
  VoxelObject sphere(sphere_package()), torus(torus_package());
  Scene grid;
  for (int i = 0; i < 144; ++i) {
    const int x = i % 12, z = i / 12;
    VoxelObject& object = (x + z) % 3 == 0 ? sphere : torus;
    glm::dmat4 place = at((x - 5.5) * 1.7, 0, -z * 1.7);
    if (&object == &torus) place = glm::rotate(place, 1.2 + 0.1 * i, glm::dvec3(1, 0.3, 0));
    grid.voxels.push_back(instance_of(object, place, 100 + i, glm::vec3(1, 0.6f + 0.002f * i, 0.8f)));
  }
  const Camera camera = looking_at({1.0, 3.0, 7.5}, {0, 0, -8});
  const RenderSettings settings = test::test_settings(192, RenderMode::ssbvb);
  const Frame batched = render(grid, settings, camera, true);
  const Frame reference = render(grid, settings, camera, false);
  expect_same_frame(batched, reference);
  EXPECT_GT(batched.stats.instances_culled, 0);
  EXPECT_GE(batched.stats.instances_per_level.size(), 2u) << "several levels";
  EXPECT_GT(batched.stats.batch_layers, 3) << "overlapping rectangles go to different layers";
  EXPECT_EQ(reference.stats.batch_layers, reference.stats.instances_drawn) << "the reference: an instance a layer";
  EXPECT_LT(batched.stats.batch_groups, batched.stats.instances_drawn * 2 / 3) << "and many instances share a draw";
  // The far instances' pre-passes draw their proxy's box, the near ones' their proxy: both in the same layers.
  EXPECT_GT(batched.stats.instances_box_proxy, 10);
  EXPECT_LT(batched.stats.instances_box_proxy, batched.stats.instances_drawn - 10);
  EXPECT_EQ(batched.stats.instances_box_proxy, reference.stats.instances_box_proxy);
}

// Mirrored, scaled, rotated and tinted instances crossing each other, and the eye inside the proxy of one
// (its back faces drawn): each keeps its own id, depth and tint.
TEST(BatchedInstances, MirroredScaledTintedAndEnclosingInstancesEqualPerInstancePasses) {
  GlContext context;
  VoxelObject sphere(sphere_package()), torus(torus_package());
  Scene scene;
  scene.voxels.push_back(instance_of(torus, glm::scale(at(-0.6, 0, 0), {-1, 1, 1}), 1));  // mirrored
  scene.voxels.push_back(
      instance_of(torus, glm::rotate(at(0.5, 0.2, -0.8, 1.4), 0.9, glm::dvec3(0, 1, 0.4)), 2, {1.0f, 0.4f, 0.2f}));
  scene.voxels.push_back(instance_of(sphere, glm::scale(at(0.3, -0.4, -2.5), {1.8, 0.6, 1.0}), 3, {0.3f, 1, 0.5f}));
  scene.voxels.push_back(instance_of(sphere, at(-1.5, 0.8, -1.2, 0.5), 4));
  scene.voxels.push_back(instance_of(torus, glm::scale(at(1.2, -0.6, -0.3, 0.7), {1, -1, 1}), 5, {0.5f, 0.5f, 1}));
  // Beside the eye, which is inside its bounding sphere: its pre-pass draws back faces.
  scene.voxels.push_back(instance_of(sphere, at(-0.15, 0.65, 3.08, 0.3), 6, {0.9f, 0.9f, 0.2f}));
  const Camera camera = looking_at({0.2, 0.3, 3.5}, {0, 0, -1});
  const RenderSettings settings = test::test_settings(160, RenderMode::ssbvb, 7);
  const Frame batched = render(scene, settings, camera, true);
  const Frame reference = render(scene, settings, camera, false);
  expect_same_frame(batched, reference);
  EXPECT_EQ(batched.stats.instances_drawn, 6);
  // Every instance is seen, with its tint.
  for (std::uint32_t id = 1; id <= 6; ++id) {
    std::size_t n = 0;
    for (std::uint32_t v : batched.images.object_id) n += v == id;
    EXPECT_GT(n, 20u) << "instance " << id;
  }
}

// A cluster behind a wall of large instances: some of it hidden (found so by both paths), some peeking out.
TEST(BatchedInstances, PartlyOccludedClusterEqualsPerInstancePassesAndCountsTheSameHidden) {
  GlContext context;
  VoxelObject sphere(sphere_package()), torus(torus_package());
  Scene scene;
  for (int i = 0; i < 3; ++i) scene.voxels.push_back(instance_of(sphere, at(-1.4 + 1.4 * i, 0, 0, 0.8), 10 + i));
  for (int i = 0; i < 60; ++i) {
    const double a = i * 2.399963, r = 0.25 * std::sqrt(double(i));
    VoxelObject& object = i % 2 ? torus : sphere;
    scene.voxels.push_back(instance_of(
        object,
        glm::rotate(at(r * std::cos(a), r * std::sin(a) * 0.6, -2.5 - 0.05 * i, 0.3), 0.3 * i, glm::dvec3(0.2, 1, 0.1)),
        100 + i, glm::vec3(0.4f + 0.01f * i, 0.8f, 1.0f)));
  }
  const Camera camera = looking_at({0, 0.2, 5}, {0, 0, 0});
  RenderSettings settings = test::test_settings(160, RenderMode::ssbvb);
  const Frame batched = render(scene, settings, camera, true);
  const Frame reference = render(scene, settings, camera, false);
  expect_same_frame(batched, reference);
  EXPECT_GT(reference.stats.instances_occluded, 3) << "the wall hides part of the cluster";
  EXPECT_LT(reference.stats.instances_occluded, 55) << "and not all of it";
  // Without occlusion culling the frame is the same and nothing is counted hidden, batched or not.
  settings.occlusion_culling = false;
  const Frame unculled = render(scene, settings, camera, true);
  EXPECT_EQ(unculled.images.object_id, batched.images.object_id);
  EXPECT_EQ(unculled.stats.instances_occluded, 0);
}

// The points mode batches too (one instanced draw per package and level): the same frame as per instance.
TEST(BatchedInstances, PointsModeEqualsPerInstanceDraws) {
  GlContext context;
  VoxelObject sphere(sphere_package()), torus(torus_package());
  Scene scene;
  for (int i = 0; i < 24; ++i)
    scene.voxels.push_back(
        instance_of(i % 2 ? torus : sphere,
                    glm::rotate(at((i % 6 - 2.5) * 1.3, (i / 6 - 1.5) * 1.1, -0.4 * i), 0.5 * i, glm::dvec3(1, 0, 0)),
                    i, glm::vec3(1, 0.5f + 0.02f * i, 0.7f)));
  const Camera camera = looking_at({0.5, 0.5, 6}, {0, 0, -3});
  const RenderSettings settings = test::test_settings(160, RenderMode::points);
  const Frame batched = render(scene, settings, camera, true);
  const Frame reference = render(scene, settings, camera, false);
  expect_same_frame(batched, reference);
}
