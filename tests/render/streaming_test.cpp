// Streaming under a GPU memory budget (issue 7): with a budget smaller than every level of the scene the
// frames converge to the unlimited-budget frame, the budget is never exceeded, and a frame drawn while levels
// are missing shows coarser voxels, never holes.
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "render_support.h"
#include "vxp/formats/error.h"
#include "vxp/runtime/gl_context.h"
#include "vxp/runtime/gpu_lookup_table.h"
#include "vxp/runtime/gpu_point_cloud.h"
#include "vxp/runtime/voxel_object.h"

using namespace vxp;

namespace {

struct Fixture {
  std::filesystem::path package = test::sphere_package(8);
  Camera camera;
  Fixture() {
    camera.eye = {1.0, 1.2, 4.5};
    camera.target = {0, 0, -8};
  }
  // Five instances going away from the camera: each wants a different level.
  Scene scene(VoxelObject& object) const {
    Scene s;
    for (int i = 0; i < 5; ++i) {
      VoxelInstance v(&object);
      v.transform = glm::translate(glm::dmat4(1), {i * 0.8 - 1.6, 0, -6.0 * i * i});
      v.id = i;
      s.voxels.push_back(v);
    }
    return s;
  }
};

// Pixels the reference covers that `frame` leaves empty.
std::size_t holes(const FrameImages& frame, const FrameImages& reference) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < frame.pixels(); ++i) n += reference.coverage[i] && !frame.coverage[i];
  return n;
}

// The converged frame is the unlimited one: the same ids, colours within a step of rounding.
void expect_same_frame(const FrameImages& frame, const FrameImages& reference) {
  EXPECT_EQ(frame.object_id, reference.object_id);
  int worst = 0;
  for (std::size_t i = 0; i < frame.colour.size(); ++i)
    worst = std::max(worst, std::abs(int(frame.colour[i]) - int(reference.colour[i])));
  EXPECT_LE(worst, 1) << "the converged frame is the unlimited one";
}

// GPU bytes of the points and lookup table of every stored level of the package (what no streaming keeps).
std::uint64_t all_levels_bytes(const std::filesystem::path& package) {
  VoxelObject object(package);
  std::uint64_t total = 0;
  for (std::uint32_t level : object.levels()) {
    total += object.points(level).gpu_bytes();
    total += object.lookup(level, LookupBackend::automatic).gpu_bytes();
  }
  return total;
}

}  // namespace

TEST(Streaming, ConvergesToTheUnlimitedFrameWithinTheBudgetAndNeverHoles) {
  const Fixture f;
  GlContext context;
  const RenderSettings settings = test::test_settings(160, RenderMode::ssbvb);

  VoxelObject unlimited_object(f.package);
  Renderer unlimited(settings);
  const FrameStats reference_stats = unlimited.render(f.scene(unlimited_object), f.camera);
  const FrameImages reference = unlimited.read_back();
  ASSERT_GE(reference_stats.instances_per_level.size(), 3u) << "the instances want several levels";
  const auto bytes = unlimited_object.gpu_bytes();
  const std::uint64_t wanted = bytes.at("points") + bytes.at("lookup");
  const std::uint64_t everything = all_levels_bytes(f.package);

  RenderSettings streamed = settings;
  // Room for the wanted levels and the coarsest, with a little slack, but not for every level; an eighth of
  // that uploaded per frame at most, so the convergence takes several frames.
  streamed.gpu_budget_bytes = wanted + wanted / 4 + 65536;
  ASSERT_LT(streamed.gpu_budget_bytes, everything);
  streamed.upload_bytes_per_frame = wanted / 8;
  streamed.wait_for_decodes = true;  // frames to converge independent of the machine's load
  VoxelObject object(f.package);
  Renderer renderer(streamed);
  const Scene scene = f.scene(object);
  int standing_in_frames = 0, complete_at = -1;
  for (int frame = 0; frame < 40 && complete_at < 0; ++frame) {
    const FrameStats stats = renderer.render(scene, f.camera);
    ASSERT_TRUE(stats.streaming);
    ASSERT_LE(stats.stream.resident_bytes, streamed.gpu_budget_bytes) << "frame " << frame;
    const auto held = object.gpu_bytes();
    ASSERT_LE(held.at("points") + held.at("lookup"), streamed.gpu_budget_bytes) << "frame " << frame;
    // Within the per-frame upload budget, unless one unit larger than it went alone.
    ASSERT_TRUE(stats.stream.bytes_uploaded <= streamed.upload_bytes_per_frame ||
                stats.stream.uploaded + stats.stream.pages_uploaded == 1)
        << "frame " << frame << ": " << stats.stream.bytes_uploaded << " bytes uploaded";
    const FrameImages images = renderer.read_back();
    EXPECT_EQ(holes(images, reference), 0u) << "frame " << frame << ": streaming must not hole the image";
    if (stats.stream.instances_standing_in > 0) ++standing_in_frames;
    if (stats.stream.instances_standing_in == 0 && stats.stream.pending == 0) {
      complete_at = frame;
      expect_same_frame(images, reference);
      EXPECT_EQ(stats.instances_per_level, reference_stats.instances_per_level);
    }
  }
  EXPECT_GE(complete_at, 2) << "an eighth of the wanted bytes a frame: several frames to converge";
  EXPECT_GE(standing_in_frames, 2);
}

TEST(Streaming, ATooSmallBudgetGivesTheNearestTheirLevelsAndNeverExceedsIt) {
  const Fixture f;
  GlContext context;
  const RenderSettings settings = test::test_settings(160, RenderMode::ssbvb);
  VoxelObject unlimited_object(f.package);
  Renderer unlimited(settings);
  const FrameStats reference_stats = unlimited.render(f.scene(unlimited_object), f.camera);
  const FrameImages reference = unlimited.read_back();

  // What the nearest instance alone holds, streamed to completion under a budget that holds everything (its
  // level's pages in and near the view, and the level below standing in).
  const std::uint64_t nearest = [&] {
    RenderSettings ample = settings;
    ample.gpu_budget_bytes = std::uint64_t(1) << 40;
    ample.wait_for_decodes = true;
    VoxelObject object(f.package);
    Renderer renderer(ample);
    Scene scene = f.scene(object);
    scene.voxels.resize(1, VoxelInstance(&object));
    for (int frame = 0; frame < 20; ++frame) {
      const FrameStats stats = renderer.render(scene, f.camera);
      if (stats.stream.pending == 0 && stats.stream.instances_standing_in == 0) return stats.stream.resident_bytes;
    }
    ADD_FAILURE() << "an ample budget did not complete the view";
    return std::uint64_t(0);
  }();

  // Budgets from that down, until the farther instances cannot all have their levels: what the nearest needs
  // less (pages ahead of the view, the level standing in) gives way first, so the first such budget still
  // gives the nearest its level. Every frame of every budget holds it and shows no hole.
  bool tight = false;
  for (std::uint64_t budget = nearest; !tight && budget > nearest / 4; budget = budget * 17 / 20) {
    RenderSettings streamed = settings;
    streamed.gpu_budget_bytes = budget;
    streamed.wait_for_decodes = true;
    VoxelObject object(f.package);
    Renderer renderer(streamed);
    const Scene scene = f.scene(object);
    FrameStats stats;
    for (int frame = 0; frame < 25; ++frame) {
      stats = renderer.render(scene, f.camera);
      ASSERT_LE(stats.stream.resident_bytes, budget) << "frame " << frame;
      ASSERT_EQ(holes(renderer.read_back(), reference), 0u) << "budget " << budget << ", frame " << frame;
    }
    tight = stats.stream.instances_standing_in > 0;
    if (tight) {
      EXPECT_EQ(stats.level, reference_stats.level) << "budget " << budget << ": the nearest at its level";
    }
  }
  EXPECT_TRUE(tight) << "no budget down to a quarter of the nearest's made the others stand in";
}

TEST(Streaming, ABudgetBelowTheCoarsestLevelIsAUsageError) {
  const Fixture f;
  GlContext context;
  RenderSettings settings = test::test_settings(64, RenderMode::ssbvb);
  settings.gpu_budget_bytes = 16;
  VoxelObject object(f.package);
  Renderer renderer(settings);
  try {
    renderer.render(f.scene(object), f.camera);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::usage);
    EXPECT_NE(std::string(e.what()).find("coarsest level"), std::string::npos) << e.what();
  }
}

namespace {

// OnlyThePagesInViewAreLoadedAndTheFrameIsTheUnlimitedOne with surface_slab_cells `slab`.
void only_the_pages_in_view_are_loaded(float slab) {
  const Fixture f;
  GlContext context;
  RenderSettings settings = test::test_settings(160, RenderMode::ssbvb);
  settings.lod = 8;
  settings.surface_slab_cells = slab;
  Camera camera;
  camera.eye = {0.3, 0.2, 2.2};
  camera.target = {0.9, 0.2, 0};  // the sphere's centre is near the left edge of the view
  auto one = [](VoxelObject& object) {
    Scene s;
    s.voxels.emplace_back(&object);
    return s;
  };
  VoxelObject unlimited_object(f.package);
  Renderer unlimited(settings);
  unlimited.render(one(unlimited_object), camera);
  const FrameImages reference = unlimited.read_back();

  RenderSettings streamed = settings;
  streamed.gpu_budget_bytes = std::uint64_t(1) << 40;
  streamed.upload_bytes_per_frame = 256 << 10;  // a few dozen pages a frame
  streamed.wait_for_decodes = true;
  VoxelObject object(f.package);
  Renderer renderer(streamed);
  const Scene scene = one(object);
  int complete_at = -1;
  std::uint64_t pages_uploaded = 0;
  FrameStats stats;
  for (int frame = 0; frame < 60 && complete_at < 0; ++frame) {
    stats = renderer.render(scene, camera);
    pages_uploaded += stats.stream.pages_uploaded;
    const FrameImages images = renderer.read_back();
    ASSERT_EQ(holes(images, reference), 0u) << "frame " << frame;
    if (stats.stream.instances_standing_in == 0 && stats.stream.pending == 0) {
      complete_at = frame;
      expect_same_frame(images, reference);
    }
  }
  ASSERT_GE(complete_at, 2) << "a few dozen pages a frame: several frames to converge";
  EXPECT_EQ(stats.level, 8);
  // Level 8 and level 7 below it (it stands in while level 8 streams) hold the pages in view.
  ASSERT_TRUE(object.has_lookup(8, streamed.lookup) && object.has_lookup(7, streamed.lookup));
  const GpuLookupTable &table = object.lookup(8, streamed.lookup), &below = object.lookup(7, streamed.lookup);
  EXPECT_GT(table.pages_resident(), 0u);
  EXPECT_LT(table.pages_resident(), table.page_count() * 7 / 10) << "pages outside the view stay on disk";
  EXPECT_LT(below.pages_resident(), below.page_count() * 7 / 10);
  EXPECT_EQ(pages_uploaded, table.pages_resident() + below.pages_resident()) << "each page uploaded once";
  EXPECT_EQ(stats.stream.pages_evicted, 0u);
}

}  // namespace

// Pages are the unit streamed: with a view of part of the object, only the pages in the view frustum are
// loaded at its level, and the converged frame is the unlimited one; no frame on the way leaves a pixel of it
// empty (the levels standing in cover what the finer one does), with whole cubes as with surface slabs.
TEST(Streaming, OnlyThePagesInViewAreLoadedAndTheFrameIsTheUnlimitedOne) {
  for (const float slab : {0.0f, RenderSettings{}.surface_slab_cells}) {
    SCOPED_TRACE("surface_slab_cells " + std::to_string(slab));
    only_the_pages_in_view_are_loaded(slab);
  }
}
