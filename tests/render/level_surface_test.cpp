// What a package's 2.1 sections change in a frame: each level's own proxy (level_proxy_mesh) starts and stops the
// filter's rays closer to that level's voxels than the whole object's proxy does, for the same frame; the surface
// offsets (surface_offsets) put each voxel's fragment on its surface plane, closer to the mesh than the cell's
// centre plane, alike in the ssbvb and raytrace modes.
#include <gtest/gtest.h>

#include "render_support.h"
#include "tests/voxelize/analytic_meshes.h"
#include "tools/render/frame_comparison.h"
#include "tools/render/reference_mesh.h"
#include "vxp/formats/package_reader.h"
#include "vxp/formats/package_writer.h"
#include "vxp/runtime/gl_context.h"
#include "vxp/runtime/voxel_object.h"

using namespace vxp;

namespace {

void expect_same_frame(const FrameImages& a, const FrameImages& b, const std::string& what) {
  std::size_t coverage = 0, depth = 0, id = 0;
  float worst = 0;
  for (std::size_t i = 0; i < a.pixels(); ++i) {
    coverage += a.coverage[i] != b.coverage[i];
    depth += a.depth[i] != b.depth[i];
    worst = std::max(worst, std::abs(a.depth[i] - b.depth[i]));
    id += a.object_id[i] != b.object_id[i];
  }
  EXPECT_EQ(coverage, 0u) << what;
  EXPECT_EQ(depth, 0u) << what << ": worst " << worst;
  EXPECT_EQ(id, 0u) << what;
  EXPECT_EQ(a.colour, b.colour) << what;
}

// The package without its surface_offsets sections: what a 2.0 reader draws, the planes through the cells' centres.
std::filesystem::path without_offsets(const std::filesystem::path& package) {
  const auto path = package.parent_path() / (package.stem().string() + "-no-offsets.vxp");
  const PackageReader reader(package);
  PackageWriter writer(path);
  writer.copy_from(reader, [](const SectionInfo& s) { return s.kind != pkg::SectionKind::surface_offsets; });
  writer.commit();
  return path;
}

}  // namespace

// The torus: its whole-object proxy (meshed at level 6 with a margin) covers the hole's rim loosely; level 7's
// own proxy is tightened to level 7's cells: the same voxels hit, so the same frame, in fewer steps. Level 4's
// cells are cubes far larger than level 6's, which the whole object's proxy does not enclose (it cuts their
// corners off: what the renderer drew before each level had its own); level 4's own proxy does, so the ssbvb
// covers what the ray tracer, which needs no proxy, covers.
TEST(LevelProxies, TheLevelsOwnProxyDrawsTheSameFrameInFewerStepsAndEnclosesCoarseCells) {
  const auto package = test::torus_package();
  GlContext context;
  VoxelObject object(package);
  Scene scene;
  scene.voxels.push_back(&object);
  const Camera camera = test::orbit_around(package, 30, 50);
  for (const int level : {7, 4}) {
    const std::string what = "level " + std::to_string(level);
    RenderSettings own = test::test_settings(160, RenderMode::ssbvb, level), whole = own, traced = own;
    whole.per_level_proxy = false;
    traced.mode = RenderMode::raytrace;
    const test::RenderedFrame a = test::render_scene(scene, own, camera), b = test::render_scene(scene, whole, camera),
                              r = test::render_scene(scene, traced, camera);
    EXPECT_GT(a.stats.slots_filled, 1000u) << what;
    expect_same_frame(a.images, r.images, what + ", against the ray tracer");
    if (level == 7) {
      expect_same_frame(a.images, b.images, what + ", against the whole object's proxy");
      EXPECT_LT(a.stats.mean_steps, 0.8 * b.stats.mean_steps) << what;
      EXPECT_GT(object.proxy(7, true).triangle_count(), object.proxy(7, false).triangle_count()) << what;
    } else {
      EXPECT_LT(b.stats.slots_filled, a.stats.slots_filled) << what << ": the whole object's proxy cuts corners";
    }
  }
}

// A sphere at level 6, its cells about 3 pixels wide: against its triangles, the offsets bring the depth closer
// than the cells' centre planes do, by the same amount in both voxel modes, without moving the coverage. Measured
// when written: mean 0.66 cells with offsets, 0.85 without (p95 2.1 both: at grazing angles the plane leaves the
// cube and its depth is clamped to the cube, and the cubes' dilated rim dominates; issue 26's slab is not built).
TEST(SurfaceOffsets, BringEachVoxelsDepthTowardsItsSurfaceAlikeInSsbvbAndRaytrace) {
  const TriangleSoup sphere = test::icosphere({0.1, 0.2, -0.1}, 1.0, 5);
  const auto package = test::converted_package("icosphere", sphere, 6);
  const auto centres = without_offsets(package);
  GlContext context;
  const MeshData mesh = reference_mesh_of(sphere);
  const Camera camera = test::orbit_around(package, 30, 20);
  const double cell = test::cell_size(package, 6);
  std::vector<FrameImages> by_mode;
  for (const RenderMode mode : {RenderMode::ssbvb, RenderMode::raytrace}) {
    const RenderSettings settings = test::test_settings(192, mode, 6);
    const FrameImages reference = test::render_mesh(mesh, settings, camera);
    const FrameImages placed = test::render_package(package, settings, camera);
    const FrameImages centred = test::render_package(centres, settings, camera);
    const FrameComparison on = compare_frames(placed, reference, cell), off = compare_frames(centred, reference, cell);
    SCOPED_TRACE(std::string(to_string(mode)) + ": with offsets " + to_json(on).dump() + ", without " +
                 to_json(off).dump());
    EXPECT_GT(on.interior_pixels, 5000u);
    EXPECT_EQ(on.hole_fraction, 0.0);
    EXPECT_LT(on.depth_error_mean, 0.85 * off.depth_error_mean);
    EXPECT_LE(on.depth_error_mean, 0.75);
    EXPECT_EQ(placed.coverage, centred.coverage) << "the offsets move depth, not coverage";
    by_mode.push_back(placed);
  }
  expect_same_frame(by_mode[0], by_mode[1], "ssbvb against raytrace");
}
