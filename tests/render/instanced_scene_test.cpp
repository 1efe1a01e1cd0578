// Scenes of many instances of one package (issue 7): instances against the triangles they stand for,
// culling and occlusion through the frame counters (what they skip, and that they never change the image),
// a level per instance, the paper's 4096-instance grid at a small size, and occlusion between triangles and
// voxels in both directions.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include <glm/gtc/matrix_transform.hpp>

#include "render_support.h"
#include "tests/voxelize/analytic_meshes.h"
#include "tools/render/frame_comparison.h"
#include "tools/render/reference_mesh.h"
#include "vxp/runtime/gl_context.h"
#include "vxp/runtime/voxel_object.h"

using namespace vxp;

namespace {

using test::at;
using test::instance_of;
using test::looking_at;

using test::sphere_package;
using Frame = test::RenderedFrame;
using test::render_scene;

std::size_t count_id(const FrameImages& f, std::uint32_t id) {
  std::size_t n = 0;
  for (std::uint32_t v : f.object_id) n += v == id;
  return n;
}

int max_colour_difference(const FrameImages& a, const FrameImages& b) {
  int worst = 0;
  for (std::size_t i = 0; i < a.colour.size(); ++i)
    worst = std::max(worst, std::abs(int(a.colour[i]) - int(b.colour[i])));
  return worst;
}

}  // namespace

// Three instances of one package (one mirrored, one scaled and tinted) against the same three placements of the
// sphere's triangles: every instance covers what its triangles cover, at their depth, with its tint and id.
TEST(Instances, MatchTheirTrianglesWhereverTheyArePlaced) {
  const auto package = sphere_package(8);
  GlContext context;
  VoxelObject object(package);
  const glm::dmat4 placements[3] = {at(-1.3, 0, 0), glm::scale(at(1.3, 0, 0), {-1, 1, 1}),  // mirrored
                                    glm::rotate(at(0, 0, -2.2, 1.5), 0.7, glm::dvec3(0.3, 1, 0.2))};
  const glm::vec3 tint(1.0f, 0.5f, 0.25f);
  Scene voxels;
  for (std::uint32_t i = 0; i < 3; ++i)
    voxels.voxels.push_back(instance_of(object, placements[i], 10 + i, i == 2 ? tint : glm::vec3(1)));
  const MeshData triangles = reference_mesh_of(test::icosphere({0, 0, 0}, 1.0, 5));
  std::vector<std::unique_ptr<MeshObject>> meshes;
  Scene reference;
  for (const glm::dmat4& p : placements) {
    meshes.push_back(std::make_unique<MeshObject>(triangles, p));
    reference.meshes.push_back(meshes.back().get());
  }
  const Camera camera = looking_at({0.5, 1.5, 6.5}, {0, 0, -0.6});
  const Frame frame = render_scene(voxels, test::test_settings(200, RenderMode::ssbvb, 8), camera);
  const Frame mesh = render_scene(reference, test::test_settings(200, RenderMode::mesh), camera);

  const FrameComparison error = compare_frames(frame.images, mesh.images, object.cell_size_world(8));
  EXPECT_GE(error.silhouette_iou, 0.97);
  EXPECT_LE(error.hole_fraction, 0.005);
  EXPECT_EQ(error.non_finite_values, 0u);
  EXPECT_EQ(frame.stats.instances_drawn, 3);
  // Which instance each pixel shows agrees with which triangles are nearest there.
  std::size_t both = 0, agree = 0;
  for (std::size_t i = 0; i < frame.images.pixels(); ++i) {
    if (frame.images.object_id[i] == kNoObject || mesh.images.object_id[i] == kNoObject) continue;
    ++both;
    agree += frame.images.object_id[i] - 10 == mesh.images.object_id[i] - reference.mesh_id_base;
  }
  EXPECT_GT(both, 6000u);
  EXPECT_GE(double(agree) / both, 0.995);
  // Depth against each instance's own triangles, in cells of that instance (the third is 1.5 times larger):
  // about a cell, as for one object (the first voxel a ray meets lies up to a cell outside the surface).
  const double scales[3] = {1, 1, 1.5};
  for (std::uint32_t k = 0; k < 3; ++k) {
    double sum = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < frame.images.pixels(); ++i)
      if (frame.images.object_id[i] == 10 + k && mesh.images.object_id[i] == reference.mesh_id_base + k) {
        sum += std::abs(frame.images.depth[i] - mesh.images.depth[i]);
        ++n;
      }
    EXPECT_GT(n, 500u) << "instance " << k;
    EXPECT_LE(sum / n / (object.cell_size_world(8) * scales[k]), 1.25) << "instance " << k;
  }
  // The tint multiplies the albedo of that instance only.
  for (std::size_t i = 0; i < frame.images.pixels(); ++i) {
    if (frame.images.object_id[i] != 12) continue;
    const float* a = &frame.images.albedo[3 * i];
    ASSERT_NEAR(a[1] / a[0], 0.5, 0.02);
    ASSERT_NEAR(a[2] / a[0], 0.25, 0.02);
  }
}

// Instances behind the camera and beside the view cost nothing: no filter pixels, no pages, no uploads.
TEST(Instances, OutsideTheFrustumCostNothing) {
  const auto package = sphere_package();
  GlContext context;
  VoxelObject object(package);
  const Camera camera = looking_at({0, 0, 4}, {0, 0, 0});
  const RenderSettings settings = test::test_settings(128, RenderMode::ssbvb);
  Scene alone;
  alone.voxels.push_back(instance_of(object, at(0, 0, 0), 0));
  Scene crowded = alone;
  for (int i = 0; i < 40; ++i) {
    crowded.voxels.push_back(instance_of(object, at(-3 + 0.15 * i, 0, 9), 100 + i));  // behind the eye
    crowded.voxels.push_back(instance_of(object, at(40 + i, 0, 0), 200 + i));         // far to the right
  }
  const Frame one = render_scene(alone, settings, camera);
  const Frame many = render_scene(crowded, settings, camera);
  EXPECT_EQ(many.stats.instances_culled, 80);
  EXPECT_EQ(many.stats.instances_drawn, 1);
  EXPECT_EQ(many.stats.filter_pixels, one.stats.filter_pixels);
  EXPECT_EQ(many.stats.slots_filled, one.stats.slots_filled);
  EXPECT_EQ(many.stats.pages_resident, one.stats.pages_resident);
  EXPECT_EQ(many.images.object_id, one.images.object_id);
  EXPECT_EQ(many.images.coverage, one.images.coverage);
}

// A small sphere wholly behind a big one is found hidden (its pre-pass passes nothing, its filter marches
// nothing) and the frame is the big one's; moved so it peeks out, it is drawn and never counted hidden.
TEST(Instances, OccludedInstanceIsCulledAndAVisibleOneNever) {
  const auto package = sphere_package();
  GlContext context;
  VoxelObject object(package);
  const Camera camera = looking_at({0, 0, 6}, {0, 0, 0});
  RenderSettings settings = test::test_settings(160, RenderMode::ssbvb, 7);

  Scene front;
  front.voxels.push_back(instance_of(object, at(0, 0, 0, 1.5), 1));
  Scene hidden = front;
  hidden.voxels.push_back(instance_of(object, at(0.2, 0.1, -3, 0.5), 2));
  const Frame alone = render_scene(front, settings, camera);
  const Frame with_hidden = render_scene(hidden, settings, camera);
  EXPECT_EQ(with_hidden.stats.instances_drawn, 2);
  EXPECT_EQ(with_hidden.stats.instances_occluded, 1);
  EXPECT_EQ(count_id(with_hidden.images, 2), 0u);
  EXPECT_EQ(with_hidden.images.object_id, alone.images.object_id);
  EXPECT_LE(max_colour_difference(with_hidden.images, alone.images), 1);
  // The hidden instance marched nothing: the filled slots are the front one's.
  EXPECT_EQ(with_hidden.stats.slots_filled, alone.stats.slots_filled);
  settings.occlusion_culling = false;
  const Frame unculled = render_scene(hidden, settings, camera);
  EXPECT_GT(unculled.stats.slots_filled, alone.stats.slots_filled) << "without the test the hidden one marches";
  EXPECT_EQ(unculled.images.object_id, with_hidden.images.object_id) << "the test must not change the image";
  settings.occlusion_culling = true;

  Scene peeking = front;
  peeking.voxels.push_back(instance_of(object, at(1.9, 0.3, -3, 0.8), 2));
  const Frame seen = render_scene(peeking, settings, camera);
  EXPECT_EQ(seen.stats.instances_occluded, 0);
  EXPECT_GT(count_id(seen.images, 2), 100u);
  settings.occlusion_culling = false;
  const Frame seen_unculled = render_scene(peeking, settings, camera);
  EXPECT_EQ(seen.images.object_id, seen_unculled.images.object_id);
}

// A line going into the distance: each instance gets the level of its own projected cell size, so the near
// ones are finer than the far ones.
TEST(Instances, EachInstanceIsDrawnAtTheLevelOfItsOwnSizeOnScreen) {
  const auto package = sphere_package(8);
  GlContext context;
  VoxelObject object(package);
  Scene line;
  for (int i = 0; i < 12; ++i) line.voxels.push_back(instance_of(object, at(0, 0, -3.0 * i * i), i));
  const Camera camera = looking_at({1.5, 0.8, 4}, {0, 0, -60});
  const Frame f = render_scene(line, test::test_settings(160, RenderMode::ssbvb), camera);
  ASSERT_EQ(f.stats.instances_drawn, 12);
  EXPECT_GE(f.stats.instances_per_level.size(), 3u) << "several levels along the line";
  RenderSettings probe = test::test_settings(160, RenderMode::ssbvb);
  const Renderer renderer(probe);
  EXPECT_GT(renderer.choose_level(line.voxels.front(), camera), renderer.choose_level(line.voxels.back(), camera));
  EXPECT_EQ(f.stats.level, static_cast<int>(renderer.choose_level(line.voxels.front(), camera)));
}

// The paper's Figure 9 at a test size: 4096 instances on a 64 x 64 grid, all accounted for, many of them
// visible, nothing non-finite.
TEST(Instances, FourThousandNinetySixInstancesRender) {
  const auto package = sphere_package(6);
  GlContext context;
  VoxelObject object(package);
  Scene grid;
  for (int i = 0; i < 4096; ++i)
    grid.voxels.push_back(instance_of(object, at((i % 64 - 31.5) * 2.4, 0, (i / 64 - 31.5) * 2.4), i));
  const Camera camera = looking_at({0, 45, 120}, {0, 0, 0});
  RenderSettings settings = test::test_settings(192, RenderMode::ssbvb);
  settings.height = 108;
  // Each instance's own level's proxy, never its box: the far rows draw coarse levels, whose proxies enclose
  // cubes up to a quarter of the sphere wide, and whose boxes are larger still, too large to hide behind a
  // near row (the proxies, at this view, do).
  settings.box_proxy_pixels_per_triangle = 0;
  const Frame f = render_scene(grid, settings, camera);
  EXPECT_EQ(f.stats.instances_drawn + f.stats.instances_culled + f.stats.instances_skipped, 4096);
  EXPECT_GT(f.stats.instances_drawn, 3000);
  std::set<std::uint32_t> seen;
  std::size_t covered = 0;
  for (std::size_t i = 0; i < f.images.pixels(); ++i) {
    if (!f.images.coverage[i]) continue;
    ++covered;
    ASSERT_LT(f.images.object_id[i], 4096u);
    seen.insert(f.images.object_id[i]);
    ASSERT_TRUE(std::isfinite(f.images.depth[i]) && f.images.depth[i] > 0);
    for (int k = 0; k < 3; ++k) ASSERT_TRUE(std::isfinite(f.images.normal[3 * i + k]));
  }
  EXPECT_GT(covered, f.images.pixels() / 5);
  EXPECT_GT(seen.size(), 1000u) << "most of the grid is on screen";
  EXPECT_GT(f.stats.instances_occluded, 0) << "the far rows hide behind the near ones";
}

// Triangles in front of voxels and voxels in front of triangles, in one frame: which object each pixel shows
// agrees with the all-triangle reference of the same scene.
TEST(MixedScene, OcclusionBetweenTrianglesAndVoxelsIsRightBothWays) {
  const auto package = sphere_package();
  GlContext context;
  VoxelObject object(package);
  const TriangleSoup box_soup = test::box({-0.5, -1.6, -0.3}, {0.5, 1.6, 0.3});
  const MeshObject box_front(reference_mesh_of(box_soup), at(-0.6, 0, 1.2));   // in front of the sphere's left
  const MeshObject box_behind(reference_mesh_of(box_soup), at(0.9, 0, -1.2));  // behind its right
  Scene mixed;
  mixed.voxels.push_back(instance_of(object, at(0, 0, 0), 7));
  mixed.meshes = {&box_front, &box_behind};
  const MeshObject sphere_mesh(reference_mesh_of(test::icosphere({0, 0, 0}, 1.0, 5)));
  Scene triangles;
  triangles.meshes = {&box_front, &box_behind, &sphere_mesh};
  const Camera camera = looking_at({0.3, 0.4, 5}, {0, 0, 0});
  const Frame f = render_scene(mixed, test::test_settings(160, RenderMode::ssbvb, 7), camera);
  const Frame reference = render_scene(triangles, test::test_settings(160, RenderMode::mesh), camera);
  const std::uint32_t base = mixed.mesh_id_base;
  std::size_t compared = 0, agree = 0, box_over_voxels = 0, voxels_over_box = 0;
  for (std::size_t i = 0; i < f.images.pixels(); ++i) {
    if (f.images.object_id[i] == kNoObject || reference.images.object_id[i] == kNoObject) continue;
    const std::uint32_t expected = reference.images.object_id[i] == base + 2 ? 7 : reference.images.object_id[i];
    ++compared;
    agree += f.images.object_id[i] == expected;
    box_over_voxels += f.images.object_id[i] == base + 0;
    voxels_over_box += f.images.object_id[i] == 7;
  }
  EXPECT_GT(compared, 8000u);
  EXPECT_GE(double(agree) / compared, 0.99);
  EXPECT_GT(box_over_voxels, 1000u);
  EXPECT_GT(voxels_over_box, 1000u);
  // The box behind is seen only beside the sphere: where the reference shows the sphere, so must the frame.
  std::size_t behind_wins = 0;
  for (std::size_t i = 0; i < f.images.pixels(); ++i)
    behind_wins += reference.images.object_id[i] == base + 2 && f.images.object_id[i] == base + 1;
  EXPECT_LE(behind_wins, compared / 200);
}
