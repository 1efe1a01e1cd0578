// The SSBVB image against the source triangles rendered from the same camera (the `mesh` mode), at a level
// whose cells are well under a pixel: silhouette, holes, depth and normals (DESIGN.md, "Measuring").
#include <gtest/gtest.h>

#include "render_support.h"
#include "tests/voxelize/analytic_meshes.h"
#include "tools/render/frame_comparison.h"
#include "tools/render/reference_mesh.h"
#include "vxp/runtime/gl_context.h"

using namespace vxp;

namespace {

void expect_close_to_reference(const FrameComparison& c, const std::string& what) {
  SCOPED_TRACE(what + ": " + to_json(c).dump());
  EXPECT_GE(c.silhouette_iou, 0.98);
  EXPECT_LE(c.hole_fraction, 0.005);
  EXPECT_GT(c.interior_pixels, 1000u);
  EXPECT_LE(c.depth_error_mean, 1.0);  // cells of the drawn level
  // Near the silhouette the view grazes the surface and a fraction of a cell along the normal is a few
  // cells along the view axis.
  EXPECT_LE(c.depth_error_p95, 3.0);
  EXPECT_LE(c.normal_error_mean, 10.0);  // degrees, after smoothing
  EXPECT_EQ(c.non_finite_values, 0u);
}

}  // namespace

TEST(ReferenceAccuracy, SphereMatchesItsTriangles) {
  const TriangleSoup sphere = test::icosphere({0.3, -0.2, 0.1}, 1.0, 5);
  const auto package = test::converted_package("icosphere", sphere, 9);
  GlContext context;
  const MeshData mesh = reference_mesh_of(sphere);
  for (const auto& [yaw, pitch] : {std::pair{30.0, 20.0}, std::pair{-110.0, -35.0}}) {
    const Camera camera = test::orbit_around(package, yaw, pitch);
    const RenderSettings settings = test::test_settings(192, RenderMode::ssbvb, 9);
    const FrameImages frame = test::render_package(package, settings, camera);
    const FrameImages reference = test::render_mesh(mesh, settings, camera);
    expect_close_to_reference(compare_frames(frame, reference, test::cell_size(package, 9)),
                              "yaw " + std::to_string(yaw));
  }
}

TEST(ReferenceAccuracy, StanfordBunnyMatchesItsTriangles) {
  const auto obj = test::bunny_obj();
  if (!obj) GTEST_SKIP() << "data/models/bunny.obj is absent: run scripts/fetch-model bunny (scripts/test does)";
  const TriangleSoup bunny = import_mesh(*obj);
  const auto package = test::converted_package("bunny", bunny, 9);
  GlContext context;
  const MeshData mesh = reference_mesh_of(bunny);
  for (const auto& [yaw, pitch] : {std::pair{30.0, 20.0}, std::pair{200.0, 10.0}}) {
    const Camera camera = test::orbit_around(package, yaw, pitch);
    const RenderSettings settings = test::test_settings(160, RenderMode::ssbvb, 9);
    const FrameImages frame = test::render_package(package, settings, camera);
    const FrameImages reference = test::render_mesh(mesh, settings, camera);
    expect_close_to_reference(compare_frames(frame, reference, test::cell_size(package, 9)),
                              "yaw " + std::to_string(yaw));
  }
}

TEST(ReferenceAccuracy, SmoothingBringsVoxelNormalsCloserToTheSurface) {
  const TriangleSoup sphere = test::icosphere({0, 0, 0}, 1.0, 5);
  const auto package = test::converted_package("icosphere-centred", sphere, 7);
  GlContext context;
  // Close up, cells several pixels wide: where the paper's smoothing matters.
  const Camera camera = test::orbit_around(package, 20, 10, 1.6);
  RenderSettings settings = test::test_settings(160, RenderMode::ssbvb, 7);
  const FrameImages reference = test::render_mesh(reference_mesh_of(sphere), settings, camera);
  settings.smoothing = false;
  const auto raw = compare_frames(test::render_package(package, settings, camera), reference, 1);
  settings.smoothing = true;
  const auto smoothed = compare_frames(test::render_package(package, settings, camera), reference, 1);
  EXPECT_LT(smoothed.normal_error_mean, raw.normal_error_mean) << to_json(raw) << "\n" << to_json(smoothed);
  EXPECT_EQ(smoothed.non_finite_values, 0u);
}
