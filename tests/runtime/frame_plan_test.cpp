// The frame plan (runtime/src/frame_plan.h), CPU only: the layering of instances' screen rectangles for the batched
// passes, their tiles, and whole plans of instanced scenes.
#include <gtest/gtest.h>

#include <random>
#include <set>

#include <glm/gtc/matrix_transform.hpp>

#include "runtime/src/frame_plan.h"
#include "test_support.h"
#include "vxp/runtime/voxel_object.h"

using namespace vxp;

namespace {
bool empty(const glm::ivec4& r) { return r.z <= r.x || r.w <= r.y; }
// Two rectangles share a pixel.
bool overlap(const glm::ivec4& a, const glm::ivec4& b) {
  return !empty(a) && !empty(b) && a.x < b.z && b.x < a.z && a.y < b.w && b.y < a.w;
}
}  // namespace

TEST(OverlapLayers, DisjointRectanglesShareALayerAndOverlappingOnesStackInOrder) {
  const std::vector<glm::ivec4> rects = {
      {0, 0, 10, 10}, {10, 0, 20, 10}, {5, 5, 15, 15}, {0, 0, 4, 4}, {30, 30, 30, 40}};
  const std::vector<std::uint32_t> layers = overlap_layers(rects, 64, 64);
  EXPECT_EQ(layers, (std::vector<std::uint32_t>{0, 0, 1, 1, 0})) << "touching edges do not overlap; empty is free";
}

// Random rectangles over several bins: no two of a layer overlap, and an overlapping later one is in a higher
// layer than the earlier, with the layer as low as that allows.
TEST(OverlapLayers, RandomRectanglesKeepOrderAndNeverShareALayerWhenOverlapping) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> pos(-20, 300), size(0, 90);
  std::vector<glm::ivec4> rects;
  for (int i = 0; i < 400; ++i) {
    const int x = pos(rng), y = pos(rng);
    const int x0 = std::clamp(x, 0, 256), y0 = std::clamp(y, 0, 200);  // as screen_rect clamps them
    rects.push_back({x0, y0, std::clamp(x + size(rng), x0, 256), std::clamp(y + size(rng), y0, 200)});
  }
  const std::vector<std::uint32_t> layers = overlap_layers(rects, 256, 200);
  for (std::size_t i = 0; i < rects.size(); ++i) {
    std::uint32_t lowest = 0;
    for (std::size_t j = 0; j < i; ++j)
      if (overlap(rects[i], rects[j])) {
        ASSERT_GT(layers[i], layers[j]) << i << " after " << j;
        lowest = std::max(lowest, layers[j] + 1);
      }
    ASSERT_EQ(layers[i], lowest) << i;
  }
}

TEST(RectTiles, EachTouchedTileOnceAndTheScratchLeftClear) {
  std::vector<std::uint8_t> seen(4 * 3, 0);
  std::vector<glm::uvec2> tiles;
  const glm::ivec4 rects[] = {{0, 0, 9, 8}, {7, 0, 16, 8}, {25, 17, 32, 24}, {3, 3, 3, 9}};
  append_rect_tiles(rects, 4, 30, 20, 8, seen, tiles);
  EXPECT_EQ(tiles, (std::vector<glm::uvec2>{{0, 0}, {1, 0}, {3, 2}}));
  EXPECT_EQ(std::count(seen.begin(), seen.end(), 0), 12);
}

// ---- The whole plan, on packages, without a GL context ----

namespace {

// A sphere package (levels 3..5, grid a cube of side 8 at (10, 20, 30)), written once per test binary run.
const std::filesystem::path& plan_package() {
  static const std::filesystem::path path = [] {
    const auto p = test::scratch_dir() / "plan-sphere.vxp";
    test::write_sphere_package(p);
    return p;
  }();
  return path;
}

// `rows` x `columns` instances of `object` on the XZ plane, 8 and 10 units apart, all in grazing_camera's view.
Scene grid_of(VoxelObject& object, int rows, int columns) {
  Scene scene;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < columns; ++c) {
      VoxelInstance v(&object);
      // The package's grid is a cube of side 8 centred at (14, 24, 34).
      v.transform = glm::translate(glm::dmat4(1), glm::dvec3((c - (columns - 1) / 2.0) * 8 - 14, -24, -r * 10.0 - 64));
      v.id = static_cast<std::uint32_t>(1 + r * columns + c);
      scene.voxels.push_back(v);
    }
  return scene;
}

Camera grazing_camera() {
  Camera camera;
  camera.eye = {0, 10, 10};
  camera.target = {0, 0, -60};
  return camera;
}

RenderSettings plan_settings(RenderMode mode, bool batch) {
  RenderSettings s;
  s.width = 320;
  s.height = 200;
  s.mode = mode;
  s.batch_instances = batch;
  return s;
}

bool overlaps(const glm::ivec4& a, const glm::ivec4& b) { return overlap(a, b); }

}  // namespace

// Culling, level choice and order: an instance behind the eye is culled, the others are drawn at the level whose
// cells are about a pixel (nearer: finer), and without batching every instance is a layer and a group of its own,
// nearest first.
TEST(FramePlan, CullsChoosesLevelsAndOrdersNearestFirstWithoutBatching) {
  VoxelObject object(plan_package());
  Scene scene = grid_of(object, 4, 4);
  VoxelInstance behind(&object);
  behind.transform = glm::translate(glm::dmat4(1), glm::dvec3(-14, -24, 30));
  scene.voxels.push_back(behind);
  const Camera camera = grazing_camera();
  const FramePlan plan = plan_frame(scene, camera, plan_settings(RenderMode::ssbvb, false));
  EXPECT_EQ(plan.instances_culled, 1);
  ASSERT_EQ(plan.instances.size(), 16u);
  ASSERT_EQ(plan.layers.size(), 16u);
  for (std::size_t k = 0; k < plan.instances.size(); ++k) {
    const PlannedInstance& p = plan.instances[k];
    EXPECT_EQ(plan.layers[k].instances.begin, k);
    EXPECT_EQ(plan.layers[k].groups.size(), 1u);
    if (k > 0) {
      EXPECT_GE(p.distance, plan.instances[k - 1].distance) << "nearest first";
    }
    EXPECT_EQ(p.level, choose_level(*p.instance, camera, plan_settings(RenderMode::ssbvb, false)));
    EXPECT_LE(p.rect.x, p.rect.z);
    EXPECT_LE(p.rect.y, p.rect.w);
  }
  EXPECT_EQ(plan.nearest, 0u);
  EXPECT_GE(plan.instances.front().level, plan.instances.back().level) << "the nearest is drawn finest";
  int per_level = 0;
  for (const auto& [level, count] : plan.instances_per_level) per_level += count;
  EXPECT_EQ(per_level, 16);
}

// Batched: a layer's rectangles are disjoint; an instance lies in a higher layer than every nearer instance its
// rectangle overlaps; a group holds one package at one level; its tiles cover its rectangles; its part of the
// filled list is as large as its rectangles; appended-point bits of a layer do not overlap; each table is counted
// once.
TEST(FramePlan, BatchedLayersAreDisjointKeepDepthOrderAndCoverTheirRectangles) {
  VoxelObject object(plan_package());
  const Scene scene = grid_of(object, 6, 4);
  const RenderSettings settings = plan_settings(RenderMode::ssbvb, true);
  const FramePlan plan = plan_frame(scene, grazing_camera(), settings);
  ASSERT_EQ(plan.instances.size(), 24u);
  EXPECT_GT(plan.layers.size(), 1u) << "the grazing view overlaps rectangles";
  EXPECT_LT(plan.layers.size(), 24u) << "and some share a layer";
  std::vector<std::size_t> layer_of(plan.instances.size());
  std::set<std::pair<const VoxelObject*, std::uint32_t>> counted;
  std::uint32_t draws = 0;
  for (std::size_t l = 0; l < plan.layers.size(); ++l) {
    const PlannedLayer& layer = plan.layers[l];
    std::uint64_t bits = 0, filled = 0;
    for (const PlannedGroup& g : layer.groups) {
      EXPECT_EQ(g.draw, draws++);
      EXPECT_EQ(g.filled_base, filled);
      const PlannedInstance& first = plan.instances[g.instances.begin];
      if (g.first_of_table) {
        EXPECT_TRUE(counted.insert({first.instance->object, first.level}).second);
      }
      std::set<std::pair<int, int>> tiles;
      for (std::uint32_t t = g.tile_base; t < g.tile_base + g.tile_count; ++t)
        tiles.insert({int(plan.tiles[t].x), int(plan.tiles[t].y)});
      for (std::uint32_t k = g.instances.begin; k < g.instances.end; ++k) {
        const PlannedInstance& p = plan.instances[k];
        layer_of[k] = l;
        EXPECT_EQ(p.instance->object, first.instance->object);
        EXPECT_EQ(p.level, first.level);
        filled += std::uint64_t(p.rect.z - p.rect.x) * (p.rect.w - p.rect.y);
        for (int y = p.rect.y; y < p.rect.w; y += 4)
          for (int x = p.rect.x; x < p.rect.z; x += 4) EXPECT_TRUE(tiles.count({x / 8, y / 8})) << x << "," << y;
        ASSERT_NE(p.appended_bit, kNoAppendedBits);
        EXPECT_EQ(p.appended_bit, bits) << "bits follow one another";
        bits += object.point_count(p.level);
      }
    }
    EXPECT_EQ(layer.appended_bits, bits);
    for (std::uint32_t a = layer.instances.begin; a < layer.instances.end; ++a)
      for (std::uint32_t b = a + 1; b < layer.instances.end; ++b)
        EXPECT_FALSE(overlaps(plan.instances[a].rect, plan.instances[b].rect)) << "layer " << l;
  }
  EXPECT_EQ(counted.size(), plan.instances_per_level.size()) << "each (package, level) counted once";
  for (std::size_t a = 0; a < plan.instances.size(); ++a)
    for (std::size_t b = 0; b < plan.instances.size(); ++b)
      if (plan.instances[a].distance < plan.instances[b].distance &&
          overlaps(plan.instances[a].rect, plan.instances[b].rect)) {
        EXPECT_LT(layer_of[a], layer_of[b]) << "a nearer overlapping instance is drawn in an earlier layer";
      }
}

// The points mode batches by package and level in one layer; raytrace draws an instance a layer; the mesh mode
// plans no voxel instance at all.
TEST(FramePlan, PointsGroupByPackageAndLevelRaytraceByInstanceMeshNone) {
  VoxelObject object(plan_package());
  const Scene scene = grid_of(object, 4, 4);
  const FramePlan points = plan_frame(scene, grazing_camera(), plan_settings(RenderMode::points, true));
  ASSERT_EQ(points.layers.size(), 1u);
  EXPECT_EQ(points.layers.front().groups.size(), points.instances_per_level.size());
  for (const PlannedGroup& g : points.layers.front().groups)
    for (std::uint32_t k = g.instances.begin; k < g.instances.end; ++k)
      EXPECT_EQ(points.instances[k].level, points.instances[g.instances.begin].level);
  const FramePlan one_by_one = plan_frame(scene, grazing_camera(), plan_settings(RenderMode::points, false));
  EXPECT_EQ(one_by_one.layers.front().groups.size(), 16u);
  const FramePlan raytrace = plan_frame(scene, grazing_camera(), plan_settings(RenderMode::raytrace, true));
  EXPECT_EQ(raytrace.layers.size(), 16u);
  for (std::size_t k = 1; k < raytrace.instances.size(); ++k)
    EXPECT_GE(raytrace.instances[k].distance, raytrace.instances[k - 1].distance);
  const FramePlan mesh = plan_frame(scene, grazing_camera(), plan_settings(RenderMode::mesh, true));
  EXPECT_TRUE(mesh.instances.empty());
  EXPECT_GT(mesh.depth.far_plane, mesh.depth.near_plane);
}
