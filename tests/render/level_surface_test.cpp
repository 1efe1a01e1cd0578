// What a package's 2.1 sections change in a frame: each level's own proxy (level_proxy_mesh) starts and stops the
// filter's rays closer to that level's voxels than the whole object's proxy does, for the same frame; the surface
// offsets (surface_offsets) put each voxel's fragment on its surface plane, closer to the mesh than the cell's
// centre plane, and trim each cube to a slab around that plane (RenderSettings::surface_slab_cells), so the
// silhouette and depth follow the mesh, alike in the ssbvb and raytrace modes.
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
// covers what the ray tracer, which needs no proxy, covers. Whole cubes (surface_slab_cells 0): their corners are
// what a proxy must enclose; with slabs a ray that clips a cube marches on, so the step counts compare differently.
TEST(LevelProxies, TheLevelsOwnProxyDrawsTheSameFrameInFewerStepsAndEnclosesCoarseCells) {
  const auto package = test::torus_package();
  GlContext context;
  VoxelObject object(package);
  Scene scene;
  scene.voxels.push_back(&object);
  const Camera camera = test::orbit_around(package, 30, 50);
  for (const int level : {7, 4}) {
    const std::string what = "level " + std::to_string(level);
    RenderSettings own = test::test_settings(160, RenderMode::ssbvb, level);
    own.surface_slab_cells = 0;
    RenderSettings whole = own, traced = own;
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

// A sphere at level 6, its cells about 3 pixels wide, drawn as whole cubes (surface_slab_cells 0): against its
// triangles, the offsets bring the depth closer than the cells' centre planes do, by the same amount in both voxel
// modes, without moving the coverage. Measured when written: mean 0.66 cells with offsets, 0.85 without (p95 2.1
// both: at grazing angles the plane leaves the cube and its depth is clamped to the cube, and the cubes' dilated
// rim dominates: what the slabs below remove).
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
    RenderSettings settings = test::test_settings(192, mode, 6);
    settings.surface_slab_cells = 0;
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

// The slabs (surface_slab.glsl): a ray sees a voxel only where it passes near the voxel's surface plane inside the
// cube, and marches on past a cube it only clips. On a sphere and a torus at levels whose cells are 3 and 1.5
// pixels wide, against their triangles: the silhouette tighter than the cubes' and the depth within a quarter of a
// cell on average (issue 26's goal; the cubes are about a cell off), no holes; ssbvb and raytrace cover the same
// pixels at the same depths; a package without surface offsets (planes through the centres, which say nothing of
// where the surface is) is drawn as whole cubes whatever the setting.
TEST(SurfaceSlabs, TrimTheCubesToTheSurfaceAlikeInSsbvbAndRaytraceWithoutHoles) {
  struct Case {
    std::string name;
    TriangleSoup soup;
    std::uint32_t level;
  };
  const std::vector<Case> cases = {{"icosphere", test::icosphere({0.1, 0.2, -0.1}, 1.0, 5), 6},
                                   {"torus", test::torus(1.0, 0.35, 96, 48), 7}};
  GlContext context;
  for (const Case& c : cases) {
    const auto package = test::converted_package(c.name + "-slabs", c.soup, c.level);
    const auto centres = without_offsets(package);
    const MeshData mesh = reference_mesh_of(c.soup);
    const Camera camera = test::orbit_around(package, 30, 35);
    const double cell = test::cell_size(package, c.level);
    std::vector<FrameImages> by_mode;
    for (const RenderMode mode : {RenderMode::ssbvb, RenderMode::raytrace}) {
      const RenderSettings slabs = test::test_settings(192, mode, static_cast<int>(c.level));
      RenderSettings cubes = slabs;
      cubes.surface_slab_cells = 0;
      ASSERT_GT(slabs.surface_slab_cells, 0.0f);
      const FrameImages reference = test::render_mesh(mesh, slabs, camera);
      const FrameImages trimmed = test::render_package(package, slabs, camera);
      const FrameImages whole = test::render_package(package, cubes, camera);
      const FrameComparison on = compare_frames(trimmed, reference, cell), off = compare_frames(whole, reference, cell);
      const std::string what = c.name + ", " + to_string(mode);
      SCOPED_TRACE(what + ": slabs " + to_json(on).dump() + ", cubes " + to_json(off).dump());
      EXPECT_GT(on.interior_pixels, 5000u);
      EXPECT_EQ(on.hole_fraction, 0.0);
      EXPECT_LE(on.depth_error_mean, 0.25);
      EXPECT_LT(on.depth_error_mean, 0.5 * off.depth_error_mean);
      EXPECT_GT(on.silhouette_iou, off.silhouette_iou + 0.01);
      EXPECT_LT(on.test_pixels, off.test_pixels) << "the slabs trim the cubes' rim";
      // Without offsets the setting changes nothing.
      expect_same_frame(test::render_package(centres, slabs, camera), test::render_package(centres, cubes, camera),
                        what + ", no offsets: slabs against cubes");
      by_mode.push_back(trimmed);
    }
    expect_same_frame(by_mode[0], by_mode[1], c.name + ": ssbvb against raytrace");
  }
}
