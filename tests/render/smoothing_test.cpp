// The screen-space smoothing of voxel normals (paper 3.3, shaders/smooth_normals.frag) tested as the paper states
// it: a 3x3 Gaussian whose taps lie I pixels apart, with Eq. 1
//     I = max(0, min(MaxI / (Dist - MinDist)^2, MaxI))
// and Dist each pixel's eye distance in bounding radii of its object. Against the analytic normals of a sphere and a
// torus (not the triangles they were made from), against a reference of Eq. 1 computed here on the CPU from the
// unsmoothed G-buffer, and across object boundaries and depth discontinuities, which the taps must not cross.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <iostream>
#include <numeric>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "render_support.h"
#include "vxp/runtime/gl_context.h"
#include "vxp/runtime/voxel_object.h"

using namespace vxp;

namespace {

using test::at;
using test::instance_of;

constexpr int kSize = 160;

// The view-space direction of a pixel's ray (image coordinates, row 0 at the top), scaled to one unit along the view
// axis: a point at linear depth d on it is d times this.
glm::dvec3 pixel_ray(const Camera& camera, int width, int height, int x, int y) {
  const double tan_half = std::tan(glm::radians(camera.fov_y_degrees) / 2), aspect = double(width) / height;
  return {((x + 0.5) / width * 2 - 1) * tan_half * aspect, (1 - (y + 0.5) / height * 2) * tan_half, -1.0};
}

// The world position a pixel shows.
glm::dvec3 world_position(const FrameImages& f, const Camera& camera, int x, int y) {
  const glm::dvec3 view = double(f.depth[std::size_t(y) * f.width + x]) * pixel_ray(camera, f.width, f.height, x, y);
  return camera.eye + glm::dvec3(glm::inverse(view_rotation(camera)) * glm::dvec4(view, 0));
}

glm::dvec3 normal_at(const FrameImages& f, std::size_t i) {
  return glm::dvec3(f.normal[3 * i], f.normal[3 * i + 1], f.normal[3 * i + 2]);
}

double angle_degrees(glm::dvec3 a, glm::dvec3 b) {
  return glm::degrees(std::acos(std::clamp(glm::dot(glm::normalize(a), glm::normalize(b)), -1.0, 1.0)));
}

// Voxel pixels whose (2r+1)^2 neighbourhood is all voxel pixels of the same object: away from the silhouette, where
// the taps always find their texels.
std::vector<std::size_t> interior_pixels(const FrameImages& f, int r) {
  std::vector<std::size_t> out;
  for (int y = r; y < f.height - r; ++y)
    for (int x = r; x < f.width - r; ++x) {
      const std::size_t i = std::size_t(y) * f.width + x;
      bool inside = f.coverage[i] == 2;
      for (int dy = -r; inside && dy <= r; ++dy)
        for (int dx = -r; inside && dx <= r; ++dx) {
          const std::size_t j = std::size_t(y + dy) * f.width + x + dx;
          inside = f.coverage[j] == 2 && f.object_id[j] == f.object_id[i];
        }
      if (inside) out.push_back(i);
    }
  return out;
}

// Mean angle between the frame's normals and `analytic(world position)` over `pixels`, degrees.
double mean_error_degrees(const FrameImages& f, const Camera& camera, const std::vector<std::size_t>& pixels,
                          const std::function<glm::dvec3(glm::dvec3)>& analytic) {
  const glm::dmat3 to_view(view_rotation(camera));
  double sum = 0;
  for (std::size_t i : pixels) {
    const int x = int(i % f.width), y = int(i / f.width);
    sum += angle_degrees(normal_at(f, i), to_view * analytic(world_position(f, camera, x, y)));
  }
  return sum / std::max<std::size_t>(pixels.size(), 1);
}

glm::dvec3 sphere_normal(glm::dvec3 p) { return glm::normalize(p); }  // about the origin
// The torus test::torus_package() holds (radii 0.8 and 0.25 about the z axis): away from the nearest ring point.
glm::dvec3 torus_normal(glm::dvec3 p) {
  const glm::dvec3 ring = 0.8 * glm::normalize(glm::dvec3(p.x, p.y, 0));
  return glm::normalize(p - ring);
}

// Eq. 1 as the paper writes it, with the shader's guard for Dist <= MinDist (the maximum: closer than MinDist is
// "where voxel attributes are filtered with the maximum intensity").
double eq1(double dist, double max_i, double min_dist) {
  const double d = std::max(dist - min_dist, 1e-6);
  return std::max(0.0, std::min(max_i / (d * d), max_i));
}

// The smoothing of a frame computed here from its unsmoothed G-buffer: for each voxel pixel, Dist from its depth
// along its ray in units of `unit`, I from Eq. 1, then the 3x3 Gaussian (1 2 1) of bilinear taps I pixels apart,
// each tap over the voxel texels of the pixel's own object at a depth within `tolerance` of the pixel's.
//
// The renderer's tolerance is two cells of the drawn level, and the depths of neighbouring voxels often differ by
// exactly that (surfaces kept on cube faces): whether such a texel counts is then decided by the last bit of a float
// depth, which moves with unrelated things such as the far plane (a second object). Pixels with a tap texel within
// a thousandth of the tolerance are marked `knife_edge` and left out of exact comparisons.
struct SmoothingReference {
  std::vector<glm::dvec3> normal;
  std::vector<char> knife_edge;
  std::vector<double> intensity;
};
SmoothingReference smooth_on_cpu(const FrameImages& raw, const Camera& camera, double unit, double max_i,
                                 double min_dist, double tolerance) {
  const int w = raw.width, h = raw.height;
  SmoothingReference out{std::vector<glm::dvec3>(raw.pixels()), std::vector<char>(raw.pixels(), 0),
                         std::vector<double>(raw.pixels(), 0)};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t i = std::size_t(y) * w + x;
      out.normal[i] = normal_at(raw, i);
      if (raw.coverage[i] != 2) continue;
      const double depth = raw.depth[i];
      const double dist = glm::length(depth * pixel_ray(camera, w, h, x, y)) / unit;
      const double intensity = out.intensity[i] = eq1(dist, max_i, min_dist);
      glm::dvec3 sum(0);
      double weight = 0;
      // In GL's window coordinates (y up), where the shader works.
      const double gx = x + 0.5, gy = (h - 1 - y) + 0.5;
      for (int ty = -1; ty <= 1; ++ty)
        for (int tx = -1; tx <= 1; ++tx) {
          const double kernel = (tx == 0 ? 2 : 1) * (ty == 0 ? 2 : 1);
          const double px = gx + tx * intensity - 0.5, py = gy + ty * intensity - 0.5;
          const double bx = std::floor(px), by = std::floor(py), fx = px - bx, fy = py - by;
          for (int j = 0; j < 2; ++j)
            for (int k = 0; k < 2; ++k) {
              const int sx = std::clamp(int(bx) + k, 0, w - 1), sy = std::clamp(int(by) + j, 0, h - 1);
              const std::size_t s = std::size_t(h - 1 - sy) * w + sx;
              if (raw.coverage[s] != 2 || raw.object_id[s] != raw.object_id[i]) continue;
              const double step = std::abs(raw.depth[s] - depth);
              if (std::abs(step - tolerance) < 1e-3 * tolerance) out.knife_edge[i] = 1;
              if (step > tolerance) continue;
              const double b = (k == 0 ? 1 - fx : fx) * (j == 0 ? 1 - fy : fy) * kernel;
              sum += b * normal_at(raw, s);
              weight += b;
            }
        }
      if (weight > 0) out.normal[i] = glm::normalize(sum);
    }
  return out;
}

struct Analytic {
  const char* name;
  std::filesystem::path package;
  std::function<glm::dvec3(glm::dvec3)> normal;
  double pitch;
};

std::vector<Analytic> analytic_shapes() {
  return {{"sphere", test::sphere_package(7), sphere_normal, 10}, {"torus", test::torus_package(), torus_normal, 50}};
}

test::RenderedFrame render_one(const std::filesystem::path& package, const RenderSettings& settings,
                               const Camera& camera) {
  VoxelObject object(package);
  Scene scene;
  scene.voxels.push_back(&object);
  return test::render_scene(scene, settings, camera);
}

}  // namespace

// Up close, where a cell covers a few pixels and unsmoothed normals are flat per cell, the error against the
// analytic normals falls as MaxI grows from no smoothing to about a cell's width.
TEST(Smoothing, NormalErrorAgainstTheAnalyticNormalsFallsAsMaxIGrowsUpClose) {
  GlContext context;
  for (const Analytic& shape : analytic_shapes()) {
    SCOPED_TRACE(shape.name);
    const Camera camera = test::orbit_around(shape.package, 20, shape.pitch, 1.6);
    RenderSettings settings = test::test_settings(kSize, RenderMode::ssbvb, 7);
    settings.smoothing = false;
    const test::RenderedFrame raw = render_one(shape.package, settings, camera);
    const auto pixels = interior_pixels(raw.images, 4);
    ASSERT_GT(pixels.size(), 3000u);
    std::vector<double> errors{mean_error_degrees(raw.images, camera, pixels, shape.normal)};
    settings.smoothing = true;
    const double max_is[] = {0.5, 1, 2, 3};
    for (double max_i : max_is) {
      settings.smooth_max = float(max_i);
      const test::RenderedFrame smoothed = render_one(shape.package, settings, camera);
      ASSERT_EQ(smoothed.images.coverage, raw.images.coverage);
      errors.push_back(mean_error_degrees(smoothed.images, camera, pixels, shape.normal));
    }
    std::string trace = "mean error, degrees: off " + std::to_string(errors[0]);
    for (std::size_t k = 0; k < std::size(max_is); ++k)
      trace += ", MaxI " + std::to_string(max_is[k]) + " " + std::to_string(errors[k + 1]);
    SCOPED_TRACE(trace);
    std::cout << shape.name << ": " << trace << "\n";
    for (std::size_t k = 1; k < errors.size(); ++k) EXPECT_LT(errors[k], errors[k - 1]) << "step " << k;
    EXPECT_LT(errors.back(), 0.75 * errors.front());
  }
}

// Eq. 1 pixel by pixel: the smoothed normals equal the reference computed here from the unsmoothed frame, at three
// distances and two MinDist, so the taps shrink with distance as MinDist says; and a reference with another MinDist
// does not match (the comparison can tell).
TEST(Smoothing, TheTapsShrinkWithDistanceAsEquationOneAndMinDistSay) {
  GlContext context;
  for (const Analytic& shape : analytic_shapes()) {
    SCOPED_TRACE(shape.name);
    VoxelObject object(shape.package);
    const double unit = object.source_bounds().radius;
    for (double distance : {1.4, 2.5, 5.0}) {
      const Camera camera = test::orbit_around(shape.package, 20, shape.pitch, distance);
      const double eye_to_centre = glm::length(camera.eye - object.source_bounds().centre) / unit;
      RenderSettings settings = test::test_settings(kSize, RenderMode::ssbvb, 7);
      settings.smoothing = false;
      const test::RenderedFrame raw = render_one(shape.package, settings, camera);
      const double tolerance = 2 * object.cell_size_world(7);
      for (double min_dist : {0.0, eye_to_centre - 0.5}) {
        SCOPED_TRACE("distance " + std::to_string(distance) + " radii, MinDist " + std::to_string(min_dist));
        settings.smoothing = true;
        settings.smooth_max = 3;
        settings.smooth_min_distance = float(min_dist);
        const test::RenderedFrame smoothed = render_one(shape.package, settings, camera);
        const SmoothingReference reference = smooth_on_cpu(raw.images, camera, unit, 3, min_dist, tolerance);
        const SmoothingReference other =
            smooth_on_cpu(raw.images, camera, unit, 3, min_dist == 0 ? eye_to_centre - 0.5 : 0.0, tolerance);
        std::size_t compared = 0, matched = 0, other_matched = 0, moved = 0;
        double worst = 0, mean_intensity = 0, intensity_apart = 0;
        for (std::size_t i = 0; i < raw.images.pixels(); ++i) {
          if (raw.images.coverage[i] != 2 || reference.knife_edge[i]) continue;
          ++compared;
          const double error = angle_degrees(normal_at(smoothed.images, i), reference.normal[i]);
          worst = std::max(worst, error);
          matched += error < 0.25;
          other_matched += angle_degrees(normal_at(smoothed.images, i), other.normal[i]) < 0.25;
          moved += angle_degrees(normal_at(smoothed.images, i), normal_at(raw.images, i)) > 0.25;
          mean_intensity += reference.intensity[i];
          intensity_apart += std::abs(reference.intensity[i] - other.intensity[i]);
        }
        mean_intensity /= std::max<std::size_t>(compared, 1);
        intensity_apart /= std::max<std::size_t>(compared, 1);
        std::cout << shape.name << " at " << distance << " radii, MinDist " << min_dist << ": I " << mean_intensity
                  << " px, " << matched << " of " << compared << " match (worst " << worst << " deg), other MinDist "
                  << other_matched << ", moved " << moved << "\n";
        ASSERT_GT(compared, 500u);
        EXPECT_GE(matched, compared * 999 / 1000) << "worst " << worst << " degrees";
        // Where the other MinDist would put the taps half a pixel or more elsewhere, it does not match.
        if (intensity_apart > 0.5) {
          EXPECT_LT(other_matched, compared * 9 / 10);
        }
      }
    }
  }
}

namespace {

// How the smoothed normals of object 1 differ between a frame with object 1 alone and one with others beside it:
// every pixel of object 1 in the first is one of it in the second, with the same unsmoothed G-buffer (checked), and
// `near` tells the pixels that a tap could carry across to the others (counted, to show the scene tests something).
struct SmoothingChange {
  std::size_t pixels = 0, near_others = 0, changed = 0;
  double worst_degrees = 0;
};
SmoothingChange change_of_object_1(const Scene& alone, const Scene& together, RenderSettings settings,
                                   const Camera& camera,
                                   const std::function<bool(const FrameImages&, int, int)>& near) {
  const test::RenderedFrame a = test::render_scene(alone, settings, camera),
                            b = test::render_scene(together, settings, camera);
  settings.smoothing = false;
  const test::RenderedFrame raw_a = test::render_scene(alone, settings, camera),
                            raw_b = test::render_scene(together, settings, camera);
  const VoxelInstance& first = alone.voxels.front();
  const double unit = first.source_bounds().radius, tolerance = 2 * first.cell_size_world(7);
  const auto edges_a =
      smooth_on_cpu(raw_a.images, camera, unit, settings.smooth_max, settings.smooth_min_distance, tolerance)
          .knife_edge;
  const auto edges_b =
      smooth_on_cpu(raw_b.images, camera, unit, settings.smooth_max, settings.smooth_min_distance, tolerance)
          .knife_edge;
  SmoothingChange c;
  for (std::size_t i = 0; i < a.images.pixels(); ++i) {
    if (a.images.object_id[i] != 1) continue;
    EXPECT_EQ(b.images.object_id[i], 1u) << "another object covers object 1 at pixel " << i;
    EXPECT_LT(angle_degrees(normal_at(raw_a.images, i), normal_at(raw_b.images, i)), 1e-4) << "pixel " << i;
    if (edges_a[i] || edges_b[i]) continue;
    ++c.pixels;
    c.near_others += near(b.images, int(i % a.images.width), int(i / a.images.width));
    const double angle = angle_degrees(normal_at(a.images, i), normal_at(b.images, i));
    c.worst_degrees = std::max(c.worst_degrees, angle);
    c.changed += angle > 0.1;  // float noise (the second object moves the far plane) stays under 0.03 degrees
  }
  return c;
}

// Whether a pixel of `f` within `reach` pixels of (x, y) satisfies `test`.
bool any_within(const FrameImages& f, int x, int y, int reach, const std::function<bool(std::size_t)>& test) {
  for (int dy = -reach; dy <= reach; ++dy)
    for (int dx = -reach; dx <= reach; ++dx) {
      const int sx = x + dx, sy = y + dy;
      if (sx >= 0 && sy >= 0 && sx < f.width && sy < f.height && test(std::size_t(sy) * f.width + sx)) return true;
    }
  return false;
}

// A sphere in front of another (object id `behind_id`), overlapping it on screen, with taps 4 pixels apart
// everywhere: how the front sphere's normals change with the sphere behind in the frame. `near_other` says which of
// its pixels the test is about.
SmoothingChange front_sphere_change(std::uint32_t behind_id,
                                    const std::function<bool(const FrameImages&, int, int)>& near_other) {
  const auto package = test::sphere_package(7);
  GlContext context;
  VoxelObject object(package);
  RenderSettings settings = test::test_settings(kSize, RenderMode::ssbvb, 7);
  settings.smooth_max = 4;
  settings.smooth_min_distance = 100;  // every pixel closer than MinDist: taps 4 pixels apart everywhere
  Scene front, both;
  front.voxels.push_back(instance_of(object, at(-0.4, 0, 0.5), 1));
  both = front;
  both.voxels.push_back(instance_of(object, at(1.0, 0.3, -2.0), behind_id));
  return change_of_object_1(front, both, settings, test::looking_at({0, 0, 4.5}, {0, 0, 0}), near_other);
}

}  // namespace

// The taps do not cross the depth step at the front sphere's silhouette, so its normals are the same as with the
// front sphere alone.
TEST(Smoothing, TheFrontSpheresSilhouetteNormalsDoNotSeeTheSphereBehind) {
  const SmoothingChange c = front_sphere_change(2, [](const FrameImages& f, int x, int y) {
    return any_within(f, x, y, 5, [&](std::size_t j) { return f.object_id[j] == 2; });
  });
  EXPECT_GT(c.pixels, 3000u);
  EXPECT_GT(c.near_others, 100u) << "the scene must put the sphere behind within the taps' reach";
  EXPECT_EQ(c.changed, 0u) << "worst " << c.worst_degrees << " degrees";
}

// The same depth step within one object: both spheres carry object id 1, so only the taps' depth test keeps the
// front sphere's silhouette from the sphere behind (the test above is passed by the object-id test alone: with the
// depth test removed from shaders/smooth_normals.frag it still passed).
TEST(Smoothing, TheTapsDoNotCrossADepthStepWithinOneObject) {
  const SmoothingChange c = front_sphere_change(1, [](const FrameImages& f, int x, int y) {
    const float depth = f.depth[std::size_t(y) * f.width + x];
    return any_within(f, x, y, 5, [&](std::size_t j) { return f.coverage[j] != 0 && f.depth[j] > depth + 1.0f; });
  });
  EXPECT_GT(c.pixels, 3000u);
  EXPECT_GT(c.near_others, 100u) << "the scene must put the sphere behind within the taps' reach";
  EXPECT_EQ(c.changed, 0u) << "worst " << c.worst_degrees << " degrees";
}

// Two spheres side by side at the same distance, a few pixels apart: a tap of one that lands on the other finds a
// voxel texel at about its own depth, and must still ignore it (another object). The spheres' normals at the gap face
// opposite ways, so a tap that crossed would turn them by degrees (before shaders/smooth_normals.frag's taps tested
// the object id, 6 pixels of the left sphere at the gap turned by up to 7 degrees).
TEST(Smoothing, TheTapsDoNotCrossAnObjectBoundaryAtTheSameDepth) {
  const auto package = test::sphere_package(7);
  GlContext context;
  VoxelObject object(package);
  RenderSettings settings = test::test_settings(kSize, RenderMode::ssbvb, 7);
  settings.smooth_max = 4;
  settings.smooth_min_distance = 100;  // taps 4 pixels apart everywhere
  Scene left, both;
  left.voxels.push_back(instance_of(object, at(-1.03, 0, 0), 1));
  both = left;
  both.voxels.push_back(instance_of(object, at(1.03, 0, 0), 2));
  const double tolerance = 2 * object.cell_size_world(7);
  const SmoothingChange c = change_of_object_1(
      left, both, settings, test::looking_at({0, 0, 5}, {0, 0, 0}), [&](const FrameImages& f, int x, int y) {
        const float depth = f.depth[std::size_t(y) * f.width + x];
        return any_within(f, x, y, 5, [&](std::size_t j) {
          return f.object_id[j] == 2 && std::abs(f.depth[j] - depth) <= tolerance / 2;
        });
      });
  EXPECT_GT(c.pixels, 2000u);
  EXPECT_GT(c.near_others, 5u) << "the scene must put the other sphere within the taps' reach at the same depth";
  EXPECT_EQ(c.changed, 0u) << "worst " << c.worst_degrees << " degrees";
}

// Eq. 1's Dist is in bounding radii of each pixel's own object: a large sphere far away is smoothed the same whether
// or not a small sphere nearer the camera (elsewhere on screen) is in the frame (when the renderer applied the nearest
// instance's unit and depth tolerance to the whole frame, 10,304 of the large sphere's pixels turned, by up to 1.3
// degrees; the G-buffer now carries each pixel's own).
TEST(Smoothing, EachObjectIsSmoothedInItsOwnDistanceUnit) {
  const auto package = test::sphere_package(7);
  GlContext context;
  VoxelObject object(package);
  RenderSettings settings = test::test_settings(kSize, RenderMode::ssbvb, 7);
  settings.smooth_max = 4;
  Scene large, both;
  large.voxels.push_back(instance_of(object, at(0.8, 0, -2, 2.0), 1));
  both = large;
  both.voxels.push_back(instance_of(object, at(-0.6, 0.55, 3.5, 0.25), 2));
  const SmoothingChange c = change_of_object_1(large, both, settings, test::looking_at({0, 0, 6}, {0, 0, 0}),
                                               [](const FrameImages&, int, int) { return false; });
  EXPECT_GT(c.pixels, 3000u);
  EXPECT_EQ(c.changed, 0u) << "worst " << c.worst_degrees << " degrees";
}
