// The known traps of DESIGN.md "Coordinates and precision", each as a frame: views exactly along the axes
// (zero direction components, rays along cell faces), grazing views, the eye inside the object, an object far
// from the origin, and the automatic level choice.
#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

#include "render_support.h"
#include "tests/voxelize/analytic_meshes.h"
#include "tools/render/frame_comparison.h"
#include "tools/render/reference_mesh.h"
#include "vxp/runtime/gl_context.h"
#include "vxp/runtime/voxel_object.h"

using namespace vxp;

namespace {

std::filesystem::path sphere_package() {
  return test::converted_package("icosphere", test::icosphere({0.3, -0.2, 0.1}, 1.0, 5), 9);
}

}  // namespace

TEST(ViewRobustness, ViewsExactlyAlongEachAxisHaveNoHoles) {
  const TriangleSoup soup = test::icosphere({0.3, -0.2, 0.1}, 1.0, 5);
  const auto package = sphere_package();
  GlContext context;
  const MeshData mesh = reference_mesh_of(soup);
  // +Z, +X, -Z, -X (yaw), +Y and -Y (pitch): the eye on an axis through the centre, so the central pixels'
  // rays have exactly zero components in two axes.
  const std::pair<double, double> views[] = {{0, 0}, {90, 0}, {180, 0}, {270, 0}, {0, 90}, {0, -90}};
  for (const auto& [yaw, pitch] : views) {
    const Camera camera = test::orbit_around(package, yaw, pitch);
    const RenderSettings settings = test::test_settings(129, RenderMode::ssbvb, 8);  // odd: a pixel on the axis
    const auto c = compare_frames(test::render_package(package, settings, camera),
                                  test::render_mesh(mesh, settings, camera), test::cell_size(package, 8));
    SCOPED_TRACE("yaw " + std::to_string(yaw) + " pitch " + std::to_string(pitch) + ": " + to_json(c).dump());
    EXPECT_GE(c.silhouette_iou, 0.96);  // cells ~0.7 pixel here: the conservative rim is most of the gap
    EXPECT_EQ(c.hole_fraction, 0.0);
    EXPECT_EQ(c.non_finite_values, 0u);
    EXPECT_LE(c.depth_error_mean, 1.0);
  }
}

TEST(ViewRobustness, GrazingViewOfABoxTopShowsNoHolesOrNaN) {
  const TriangleSoup box = test::box({-1, -0.2, -1}, {1, 0.2, 1});
  const auto package = test::converted_package("slab", box, 8);
  GlContext context;
  const MeshData mesh = reference_mesh_of(box);
  for (double pitch : {0.5, 2.0, 89.5}) {
    const Camera camera = test::orbit_around(package, 0.25, pitch);
    const RenderSettings settings = test::test_settings(128, RenderMode::ssbvb, 8);
    const auto c = compare_frames(test::render_package(package, settings, camera),
                                  test::render_mesh(mesh, settings, camera), test::cell_size(package, 8));
    SCOPED_TRACE("pitch " + std::to_string(pitch) + ": " + to_json(c).dump());
    EXPECT_LE(c.hole_fraction, 0.005);
    EXPECT_EQ(c.non_finite_values, 0u);
    EXPECT_GE(c.silhouette_iou, 0.9);
  }
}

TEST(ViewRobustness, EyeInsideTheObjectSeesItsInsideEverywhere) {
  const TriangleSoup sphere = test::icosphere({0, 0, 0}, 1.0, 5);
  const auto package = test::converted_package("icosphere-centred", sphere, 7);
  GlContext context;
  Camera camera;
  camera.eye = {0.1, 0.05, -0.1};
  camera.target = {1, 0.3, 0.2};
  for (RenderMode mode : {RenderMode::ssbvb, RenderMode::raytrace}) {
    FrameStats stats;
    const FrameImages frame =
        test::render_package(package, test::test_settings(96, mode, 7), camera, glm::dmat4(1), &stats);
    std::size_t covered = 0;
    for (auto c : frame.coverage) covered += c != 0;
    EXPECT_EQ(covered, frame.pixels()) << to_string(mode) << ": the sphere surrounds the eye";
    EXPECT_EQ(stats.instances_culled, 0);
  }
}

TEST(ViewRobustness, FarFromTheOriginRendersAsAtTheOrigin) {
  const auto package = sphere_package();
  GlContext context;
  const RenderSettings settings = test::test_settings(128, RenderMode::ssbvb, 8);
  const Camera near_camera = test::orbit_around(package, 30, 20);
  const glm::dvec3 offset{1e5, -1e5, 1e5};
  const glm::dmat4 far_placement = glm::translate(glm::dmat4(1), offset);
  Camera far_camera = near_camera;
  far_camera.eye += offset;
  far_camera.target += offset;
  const FrameImages at_origin = test::render_package(package, settings, near_camera);
  const FrameImages far_away = test::render_package(package, settings, far_camera, far_placement);
  EXPECT_EQ(at_origin.coverage, far_away.coverage);
  int max_colour_difference = 0;
  float max_depth_difference = 0;
  for (std::size_t i = 0; i < at_origin.colour.size(); ++i)
    max_colour_difference = std::max(max_colour_difference, std::abs(at_origin.colour[i] - far_away.colour[i]));
  for (std::size_t i = 0; i < at_origin.pixels(); ++i)
    max_depth_difference = std::max(max_depth_difference, std::abs(at_origin.depth[i] - far_away.depth[i]));
  EXPECT_LE(max_colour_difference, 1);
  EXPECT_LE(max_depth_difference, test::cell_size(package, 8) * 1e-3);
}

TEST(ViewRobustness, AutomaticLevelIsTheCoarsestWithCellsAtMostAPixel) {
  const auto package = sphere_package();
  GlContext context;
  VoxelObject object(package);
  for (double distance : {1.5, 3.0, 12.0, 60.0}) {
    const Camera camera = test::orbit_around(package, 30, 20, distance);
    const RenderSettings settings = test::test_settings(128, RenderMode::ssbvb);
    const Renderer renderer(settings);
    const std::uint32_t level = renderer.choose_level(&object, camera);
    // The pixel footprint at the nearest point of the source bounds, computed independently here.
    const Sphere bounds = object.source_bounds();
    const double nearest = glm::length(camera.eye - bounds.centre) - bounds.radius;
    const double pixel = 2 * nearest * std::tan(glm::radians(camera.fov_y_degrees / 2)) / 128;
    SCOPED_TRACE("distance " + std::to_string(distance));
    if (level < object.levels().back()) {
      EXPECT_LE(object.cell_size_world(level), pixel * (1 + 1e-9));
    }
    if (level > object.levels().front()) {
      EXPECT_GT(object.cell_size_world(level - 1), pixel);
    }
    // The automatic choice renders exactly as that level asked for by number.
    RenderSettings fixed = settings;
    fixed.lod = static_cast<int>(level);
    FrameStats auto_stats;
    const FrameImages automatic = test::render_package(package, settings, camera, glm::dmat4(1), &auto_stats);
    EXPECT_EQ(auto_stats.level, static_cast<int>(level));
    EXPECT_EQ(automatic.colour, test::render_package(package, fixed, camera).colour);
  }
}

TEST(ViewRobustness, AnObjectBehindTheCameraIsCulled) {
  const auto package = sphere_package();
  GlContext context;
  Camera camera = test::orbit_around(package, 0, 0);
  camera.target = camera.eye + (camera.eye - camera.target);  // look away
  FrameStats stats;
  const FrameImages frame =
      test::render_package(package, test::test_settings(64, RenderMode::ssbvb), camera, glm::dmat4(1), &stats);
  EXPECT_EQ(stats.instances_culled, 1);
  for (auto c : frame.coverage) ASSERT_EQ(c, 0);
  for (std::size_t i = 3; i < frame.colour.size(); i += 4)
    ASSERT_EQ(frame.colour[i], 0) << "alpha where nothing was drawn";
}
