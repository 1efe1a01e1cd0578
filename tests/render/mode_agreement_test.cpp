// ssbvb, points and raytrace find their voxels in three different ways (lookup march from the proxy, every
// point depth-tested, octree traversal without proxy); they must see the same voxels. The torus puts rays
// through a proxy concavity: they leave the proxy, cross the hole and must still find the far side.
#include <gtest/gtest.h>

#include <cmath>

#include "render_support.h"
#include "tests/voxelize/analytic_meshes.h"
#include "vxp/runtime/gl_context.h"

using namespace vxp;

namespace {

struct Agreement {
  std::size_t coverage_differs = 0;
  std::size_t covered = 0;
  std::size_t depth_differs = 0;  // both covered, depth differs by more than `tolerance`
};

Agreement agreement(const FrameImages& a, const FrameImages& b, double tolerance) {
  Agreement r;
  for (std::size_t i = 0; i < a.pixels(); ++i) {
    const bool ca = a.coverage[i] != 0, cb = b.coverage[i] != 0;
    r.covered += ca || cb;
    if (ca != cb) {
      ++r.coverage_differs;
    } else if (ca && std::abs(a.depth[i] - b.depth[i]) > tolerance) {
      ++r.depth_differs;
    }
  }
  return r;
}

void expect_modes_agree(const std::filesystem::path& package, std::uint32_t level, const Camera& camera) {
  const RenderSettings base = test::test_settings(128, RenderMode::ssbvb, static_cast<int>(level));
  FrameStats ssbvb_stats, raytrace_stats;
  const FrameImages ssbvb = test::render_package(package, base, camera, glm::dmat4(1), &ssbvb_stats);
  RenderSettings s = base;
  s.mode = RenderMode::raytrace;
  const FrameImages raytrace = test::render_package(package, s, camera, glm::dmat4(1), &raytrace_stats);
  s.mode = RenderMode::points;
  const FrameImages points = test::render_package(package, s, camera);

  const double cell = test::cell_size(package, level);
  // The filter and the ray tracer pick the first cell along the same ray: identical but for the few voxels
  // the geometry shader drops as back-facing (the ray tracer's resolve pass keeps them).
  const Agreement sr = agreement(ssbvb, raytrace, cell * 1e-3);
  EXPECT_GT(sr.covered, 2000u);
  EXPECT_LE(sr.coverage_differs, sr.covered / 500) << "ssbvb vs raytrace";
  EXPECT_LE(sr.depth_differs, sr.covered / 500) << "ssbvb vs raytrace";
  EXPECT_NEAR(double(ssbvb_stats.slots_filled), double(raytrace_stats.slots_filled),
              raytrace_stats.slots_filled / 500.0);
  // Points resolve visibility by depth test among all points, which may keep a neighbour's surface element
  // in front where the ray first enters another cube: same coverage, depth within a cell.
  const Agreement sp = agreement(ssbvb, points, cell);
  EXPECT_LE(sp.coverage_differs, sp.covered / 200) << "ssbvb vs points";
  EXPECT_LE(sp.depth_differs, sp.covered / 100) << "ssbvb vs points";
  EXPECT_GT(ssbvb_stats.billboards, 0u);
}

}  // namespace

TEST(ModeAgreement, SphereSeenTheSameByEveryMode) {
  const auto package = test::converted_package("icosphere", test::icosphere({0.3, -0.2, 0.1}, 1.0, 5), 9);
  GlContext context;
  expect_modes_agree(package, 7, test::orbit_around(package, 30, 20));
}

TEST(ModeAgreement, TorusThroughItsHoleSeenTheSameByEveryMode) {
  const auto package = test::converted_package("torus", test::torus(1.0, 0.3, 96, 32), 8);
  GlContext context;
  // Looking into the hole at a slant: rays cross the near tube, the hole and the far tube.
  expect_modes_agree(package, 8, test::orbit_around(package, 10, 60));
  expect_modes_agree(package, 6, test::orbit_around(package, 80, 5));
}

TEST(ModeAgreement, PagedAndSparseLookupGiveTheSameFrame) {
  const auto package = test::converted_package("torus", test::torus(1.0, 0.3, 96, 32), 8);
  GlContext context;
  if (!context.info().sparse_texture)
    GTEST_SKIP() << "this driver (" << context.info().renderer << ") has no GL_ARB_sparse_texture";
  const Camera camera = test::orbit_around(package, 10, 60);
  RenderSettings s = test::test_settings(128, RenderMode::ssbvb, 8);
  s.lookup = LookupBackend::paged;
  const FrameImages paged = test::render_package(package, s, camera);
  s.lookup = LookupBackend::sparse;
  const FrameImages sparse = test::render_package(package, s, camera);
  EXPECT_EQ(paged.coverage, sparse.coverage);
  EXPECT_EQ(paged.depth, sparse.depth);
  EXPECT_EQ(paged.colour, sparse.colour);
}

// Close up, the depth range spans 1e5 (near = far * 1e-5): pixel rays unprojected through the inverse
// view-projection drifted off the pixels the billboards rasterize and left holes. Every pixel the ray
// tracer fills, the SSBVB fills.
TEST(ModeAgreement, CloseUpSsbvbFillsEveryPixelTheRayTracerFills) {
  const auto package = test::converted_package("torus", test::torus(1.0, 0.3, 96, 32), 8);
  GlContext context;
  for (double distance : {1.15, 1.6}) {
    const Camera camera = test::orbit_around(package, 30, 20, distance);
    const RenderSettings ssbvb = test::test_settings(200, RenderMode::ssbvb, 8);
    RenderSettings raytrace = ssbvb;
    raytrace.mode = RenderMode::raytrace;
    const FrameImages a = test::render_package(package, ssbvb, camera);
    const FrameImages b = test::render_package(package, raytrace, camera);
    std::size_t missing = 0, covered = 0;
    for (std::size_t i = 0; i < a.pixels(); ++i) {
      covered += b.coverage[i] != 0;
      missing += b.coverage[i] != 0 && a.coverage[i] == 0;
    }
    EXPECT_GT(covered, 10000u);
    EXPECT_EQ(missing, 0u) << "distance " << distance << " radii";
  }
}
