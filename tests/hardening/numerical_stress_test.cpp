// Numerical stress (issue 8; DESIGN.md "Coordinates and precision"): the known traps of the march and of the
// voxelizer, each compared with a double-precision reference written here, independently of the code under test.
//
// Rendering: the real Renderer (raytrace and ssbvb modes) draws a converted box package; the reference casts the
// same pixel rays in double through the package's own voxels (a 3D DDA over the cells of the drawn level) and says
// which pixels must be covered and at what view depth. A pixel is judged only where the reference is unambiguous:
// five rays across the pixel (centre and +-0.25 pixel) all hit (must be covered; depth within the tolerance plus the
// spread of the five) or all miss (raytrace must leave it empty). Every frame must be free of NaN and Inf, and the
// SSBVB filter's march must stay within 3 * 2^level + 3 steps.
//
// Voxelization: slivers, needles, triangles in a cell face or along cell edges, near-duplicate vertices and
// coordinates near the float limits, against a separating-axis triangle / closed box test (13 axes) in double:
// every cell the triangle meets (the box shrunk by 1e-9 voxel) must be set, and no cell it misses (the box grown
// by 1e-9) may be.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <limits>
#include <random>

#include <unistd.h>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "tests/voxelize/analytic_meshes.h"
#include "tools/svo/package_stages.h"
#include "tools/voxelize/voxelize.h"
#include "vxp/formats/error.h"
#include "vxp/formats/lod_points.h"
#include "vxp/formats/lod_points_codec.h"
#include "vxp/formats/metadata.h"
#include "vxp/formats/package_reader.h"
#include "vxp/runtime/camera.h"
#include "vxp/runtime/gl_context.h"
#include "vxp/runtime/renderer.h"
#include "vxp/runtime/voxel_object.h"

namespace vxp::test {
namespace {

namespace fs = std::filesystem;

constexpr std::uint32_t kLevel = 6;
constexpr int kSize = 65;  // odd: the centre pixel's ray is the view axis

// A box converted at kLevel, written once per process under the temp folder (atomically: concurrent test processes
// each rename a whole file into place).
fs::path box_package() {
  static const fs::path path = [] {
    const auto dir = fs::temp_directory_path() / "vxp-tests" / "hardening-packages";
    fs::create_directories(dir);
    const auto p = dir / ("box-L" + std::to_string(kLevel) + "-" + std::to_string(::getpid()) + ".vxp");
    VoxelizeOptions options;
    options.level = kLevel;
    const VoxelGridSet grids = voxelize(box({-0.6, -0.4, -0.5}, {0.7, 0.5, 0.3}), options, "box");
    write_converted_package(octree_of(grids), package_metadata(grids), {}, p);
    return p;
  }();
  return path;
}

// The reference: the voxels of one level of a package, placed in the world, and a DDA through them in double.
struct ReferenceObject {
  GridTransform grid;
  std::uint32_t level = 0;
  int n = 0;
  double cell = 0;  // object units
  std::vector<std::uint8_t> occupied;
  glm::dmat4 placement{1}, inverse{1};

  ReferenceObject(const fs::path& package, std::uint32_t lvl, const glm::dmat4& place) : level(lvl), placement(place) {
    const PackageReader reader(package);
    grid = read_metadata(reader).grid;
    n = 1 << level;
    cell = grid.voxel_size * std::ldexp(1.0, static_cast<int>(grid.finest_level - level));
    occupied.assign(std::size_t(n) * n * n, 0);
    for (const auto& p : read_lod_points(reader, level)) occupied[index(p.x, p.y, p.z)] = 1;
    inverse = glm::inverse(placement);
  }
  std::size_t index(int x, int y, int z) const { return (std::size_t(z) * n + y) * n + x; }
  bool at(int x, int y, int z) const { return occupied[index(x, y, z)] != 0; }
  double world_cell() const { return cell * std::cbrt(std::abs(glm::determinant(glm::dmat3(placement)))); }
  glm::dvec3 cell_centre_world(int x, int y, int z) const {
    const glm::dvec3 o(grid.origin[0] + (x + 0.5) * cell, grid.origin[1] + (y + 0.5) * cell,
                       grid.origin[2] + (z + 0.5) * cell);
    return glm::dvec3(placement * glm::dvec4(o, 1));
  }
  glm::dvec3 centre_world() const {
    const double h = n * cell / 2;
    return glm::dvec3(placement * glm::dvec4(grid.origin[0] + h, grid.origin[1] + h, grid.origin[2] + h, 1));
  }

  // Where eye + t dir (t >= 0) enters and leaves the first occupied cell, or (+inf, +inf). `skip_start`: the cell
  // that holds the eye does not count.
  struct Hit {
    double enter = std::numeric_limits<double>::infinity(), exit = std::numeric_limits<double>::infinity();
    // The span of the same cell grown by 2e-3 cell on every side (the renderer's cubes are 1e-3 larger, which
    // moves an oblique ray's entry and exit by 1e-3 / sin(angle) cells).
    std::pair<double, double> grown_span{0, 0};
  };
  static std::pair<double, double> grown(const glm::dvec3& g, const glm::dvec3& gd, const int (&c)[3]) {
    double t0 = -std::numeric_limits<double>::infinity(), t1 = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
      if (gd[a] == 0) continue;
      double ta = (c[a] - 2e-3 - g[a]) / gd[a], tb = (c[a] + 1 + 2e-3 - g[a]) / gd[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
    }
    return {std::max(t0, 0.0), t1};
  }
  Hit first_hit(const glm::dvec3& eye, const glm::dvec3& dir, bool skip_start = false) const {
    const glm::dvec3 o = glm::dvec3(inverse * glm::dvec4(eye, 1)), d = glm::dmat3(inverse) * dir;
    glm::dvec3 g, gd;
    for (int a = 0; a < 3; ++a) {
      g[a] = (o[a] - grid.origin[a]) / cell;
      gd[a] = d[a] / cell;
    }
    // Slabs of [0, n]^3.
    double t0 = 0, t1 = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
      if (gd[a] == 0) {
        if (g[a] < 0 || g[a] > n) return {};
        continue;
      }
      double ta = (0 - g[a]) / gd[a], tb = (n - g[a]) / gd[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
    }
    if (t0 > t1) return {};
    int c[3], step[3];
    double t_max[3], t_delta[3];
    const double tm = t0 + 1e-9 * (t1 - t0);  // a point just inside, to pick the entry cell
    for (int a = 0; a < 3; ++a) {
      c[a] = std::clamp(static_cast<int>(std::floor(g[a] + gd[a] * tm)), 0, n - 1);
      step[a] = gd[a] > 0 ? 1 : -1;
      if (gd[a] == 0) {
        t_max[a] = t_delta[a] = std::numeric_limits<double>::infinity();
      } else {
        const double boundary = gd[a] > 0 ? c[a] + 1 : c[a];
        t_max[a] = (boundary - g[a]) / gd[a];
        t_delta[a] = 1 / std::abs(gd[a]);
      }
    }
    double t = t0;
    const int start[3] = {c[0], c[1], c[2]};
    const bool eye_inside = t0 == 0;
    for (;;) {
      const bool is_start = eye_inside && c[0] == start[0] && c[1] == start[1] && c[2] == start[2];
      // A cell the ray only touches (along an edge or at a corner: no length inside) is a tie that either side
      // may take; only a crossing counts.
      const double leave = std::min({t_max[0], t_max[1], t_max[2]});
      if (at(c[0], c[1], c[2]) && !(skip_start && is_start) && (leave - t) * glm::length(gd) > 1e-6)
        return {t, leave, grown(g, gd, c)};
      const int a = t_max[0] < t_max[1] ? (t_max[0] < t_max[2] ? 0 : 2) : (t_max[1] < t_max[2] ? 1 : 2);
      t = t_max[a];
      c[a] += step[a];
      if (c[a] < 0 || c[a] >= n) return {};
      t_max[a] += t_delta[a];
    }
  }
};

// A pinhole camera as Camera describes it: pixel (px, py), row 0 at the top, square pixels.
struct PixelRays {
  glm::dvec3 eye, forward, right, up;
  double tan_half;
  int size;
  explicit PixelRays(const Camera& camera, int image_size) : eye(camera.eye), size(image_size) {
    forward = glm::normalize(camera.target - camera.eye);
    right = glm::normalize(glm::cross(forward, camera.up));
    up = glm::cross(right, forward);
    tan_half = std::tan(glm::radians(camera.fov_y_degrees) / 2);
  }
  // Direction with a unit component along the view axis, so that the ray parameter is the view depth.
  glm::dvec3 dir(double px, double py) const {
    const double x = (2 * px / size - 1) * tan_half, y = (1 - 2 * py / size) * tan_half;
    return forward + x * right + y * up;
  }
};

struct FrameCheck {
  std::size_t must_cover = 0, missing = 0, must_be_empty = 0, extra = 0, non_finite = 0;
  double worst_depth_cells = 0;  // |depth - reference| beyond the spread across the pixel, in cells
  std::uint32_t max_steps = 0;
  std::string first_missing, worst_pixel;
};

std::ostream& operator<<(std::ostream& os, const FrameCheck& c) {
  return os << "must cover " << c.must_cover << ", missing " << c.missing << ", must be empty " << c.must_be_empty
            << ", extra " << c.extra << ", non-finite " << c.non_finite << ", worst depth error " << c.worst_depth_cells
            << " cells, max steps " << c.max_steps << c.first_missing << c.worst_pixel;
}

// Renders `packages` (each with its placement) from `camera` and checks the frame against the reference.
// `skip_start`: the reference ignores the cell that holds the eye, and depth may then be nearer than it says.
// The reference is the cubes': the frame is drawn with whole cubes unless `surface_slab_cells` says otherwise
// (slabs cover less than the cubes, never more: SlabsUnderTheSameRaysAddNoPixelAndNoNonFiniteValue).
FrameCheck render_and_check(RenderMode mode, const Camera& camera,
                            const std::vector<std::pair<fs::path, glm::dmat4>>& packages, bool skip_start = false,
                            float surface_slab_cells = 0) {
  RenderSettings settings;
  settings.width = settings.height = kSize;
  settings.mode = mode;
  settings.lod = static_cast<int>(kLevel);
  settings.stats = true;
  settings.surface_slab_cells = surface_slab_cells;
  std::vector<std::unique_ptr<VoxelObject>> objects;
  std::vector<ReferenceObject> reference;
  Scene scene;
  for (const auto& [package, placement] : packages) {
    objects.push_back(std::make_unique<VoxelObject>(package, placement));
    scene.voxels.push_back(objects.back().get());
    reference.emplace_back(package, kLevel, placement);
  }
  Renderer renderer(settings);
  const FrameStats stats = renderer.render(scene, camera);
  const FrameImages frame = renderer.read_back();

  FrameCheck check;
  check.max_steps = stats.max_steps;
  const PixelRays rays(camera, kSize);
  const double offsets[5][2] = {{0.5, 0.5}, {0.25, 0.25}, {0.75, 0.25}, {0.25, 0.75}, {0.75, 0.75}};
  for (int py = 0; py < kSize; ++py)
    for (int px = 0; px < kSize; ++px) {
      const std::size_t i = std::size_t(py) * kSize + px;
      bool finite = std::isfinite(frame.depth[i]);
      for (int k = 0; k < 3; ++k) finite &= std::isfinite(frame.normal[3 * i + k]);
      check.non_finite += !finite;
      double t[5], cell = 0;
      ReferenceObject::Hit centre;
      int hits = 0;
      for (int s = 0; s < 5; ++s) {
        t[s] = std::numeric_limits<double>::infinity();
        for (const auto& r : reference) {
          const auto h = r.first_hit(rays.eye, rays.dir(px + offsets[s][0], py + offsets[s][1]), skip_start);
          if (h.enter < t[s]) {
            t[s] = h.enter;
            if (s == 0) {
              cell = r.world_cell();
              centre = h;
            }
          }
        }
        hits += std::isfinite(t[s]);
      }
      const bool covered = frame.coverage[i] == 2;
      if (hits == 5) {
        ++check.must_cover;
        if (!covered) {
          if (check.missing++ == 0)
            check.first_missing = "; first missing pixel (" + std::to_string(px) + ", " + std::to_string(py) +
                                  ") at reference depth " + std::to_string(t[0]);
          continue;
        }
        // The renderer puts the depth where the ray crosses the voxel's surface plane, kept inside the cube
        // (shaders/voxel_surface.glsl): it must lie between where the ray enters and leaves the reference's cell.
        const double spread = *std::max_element(t, t + 5) - *std::min_element(t, t + 5);
        const double d = frame.depth[i];
        const double lo = std::min(centre.enter, centre.grown_span.first);
        const double hi = std::max(centre.exit, centre.grown_span.second);
        double error = std::max({lo - d, d - hi, 0.0}) - spread;
        if (skip_start && d < centre.enter) error = 0;  // a nearer voxel: the one around the eye
        if (error / cell > check.worst_depth_cells) {
          check.worst_depth_cells = error / cell;
          check.worst_pixel = "; worst pixel (" + std::to_string(px) + ", " + std::to_string(py) + "): depth " +
                              std::to_string(d) + ", reference cell " + std::to_string(centre.enter) + ".." +
                              std::to_string(centre.exit);
        }
      } else if (hits == 0) {
        ++check.must_be_empty;
        check.extra += covered;
      }
    }
  return check;
}

// Depth tolerance, in cells of the drawn level, outside the reference cell's span along the ray (grown by 2e-3 cell:
// the renderer's cubes are a thousandth of a cell larger, voxel_surface.glsl); floats carry about 1e-4 cell here.
double tolerance(RenderMode) { return 0.01; }

void expect_sound(RenderMode mode, const FrameCheck& c, const std::string& what, bool empty_pixels_checked = true) {
  SCOPED_TRACE(std::string(to_string(mode)) + ", " + what);
  std::cout << "  " << to_string(mode) << ", " << what << ": " << c << "\n";
  EXPECT_EQ(c.non_finite, 0u) << c;
  EXPECT_EQ(c.missing, 0u) << c;
  EXPECT_LE(c.worst_depth_cells, tolerance(mode)) << c;
  if (mode == RenderMode::raytrace && empty_pixels_checked) {
    EXPECT_EQ(c.extra, 0u) << c;
  }
  if (mode == RenderMode::ssbvb) {
    EXPECT_LE(c.max_steps, 3u * (1u << kLevel) + 3u) << c;
  }
}

const RenderMode kModes[] = {RenderMode::raytrace, RenderMode::ssbvb};

// The grid centre is a cell corner (2^L cells centred on the box), so rays through it run along cell edges.
glm::dvec3 grid_centre() { return ReferenceObject(box_package(), kLevel, glm::dmat4(1)).centre_world(); }
double cell_world() { return ReferenceObject(box_package(), kLevel, glm::dmat4(1)).world_cell(); }

Camera look(const glm::dvec3& eye, const glm::dvec3& target, const glm::dvec3& up, double fov = 40) {
  Camera c;
  c.eye = eye;
  c.target = target;
  c.up = up;
  c.fov_y_degrees = fov;
  return c;
}

TEST(NumericalStress, RaysAlongEveryAxisWithSignedZeroComponentsMissNoVoxel) {
  GlContext context;
  const glm::dvec3 centre = grid_centre();
  for (int axis = 0; axis < 3; ++axis)
    for (double sign : {1.0, -1.0})
      for (double up_sign : {1.0, -1.0}) {  // mirrors the screen axes: the zero components change sign
        glm::dvec3 offset(0), up(0);
        offset[axis] = 3 * sign;
        up[(axis + 1) % 3] = up_sign;
        const Camera camera = look(centre + offset, centre, up);
        for (RenderMode mode : kModes)
          expect_sound(
              mode, render_and_check(mode, camera, {{box_package(), glm::dmat4(1)}}),
              "eye on axis " + std::to_string(axis) + (sign > 0 ? "+" : "-") + " up " + (up_sign > 0 ? "+" : "-"));
      }
}

TEST(NumericalStress, RaysAlongCellEdgesAndDiagonalsMissNoVoxel) {
  GlContext context;
  const glm::dvec3 centre = grid_centre();
  const double cell = cell_world();
  std::vector<std::pair<std::string, Camera>> cameras;
  for (int sx : {-1, 1})
    for (int sy : {-1, 1})
      for (int sz : {-1, 1})
        cameras.emplace_back("diagonal " + std::to_string(sx) + std::to_string(sy) + std::to_string(sz),
                             look(centre + 2.0 * glm::dvec3(sx, sy, sz), centre, {0, 1, 0}));
  cameras.emplace_back("face diagonal xz", look(centre + glm::dvec3(2.5, 0, 2.5), centre, {0, 1, 0}));
  cameras.emplace_back("face diagonal xy", look(centre + glm::dvec3(2.5, 2.5, 0), centre, {0, 0, 1}));
  // Axis-parallel views whose central ray runs along a cell edge away from the centre (x and y on grid lines).
  for (int k : {-13, 7, 20}) {
    const glm::dvec3 eye = centre + glm::dvec3(k * cell, (k / 2) * cell, 3);
    cameras.emplace_back("along the cell edge " + std::to_string(k), look(eye, eye - glm::dvec3(0, 0, 1), {0, 1, 0}));
  }
  for (const auto& [name, camera] : cameras)
    for (RenderMode mode : kModes)
      expect_sound(mode, render_and_check(mode, camera, {{box_package(), glm::dmat4(1)}}), name);
}

// The same traps with the cubes trimmed to their surface slabs (the default): no pixel that every ray of it
// misses the cubes is covered, no value is non-finite, the march stays bounded, and the cells of the box's faces
// (planar: their slab holds the face) cover what the cubes cover but at the box's edges and corners, where a
// cell's plane is the mean of two or three faces and cuts the corner off.
TEST(NumericalStress, SlabsUnderTheSameRaysAddNoPixelAndNoNonFiniteValue) {
  GlContext context;
  const glm::dvec3 centre = grid_centre();
  const float slab = RenderSettings{}.surface_slab_cells;
  ASSERT_GT(slab, 0.0f);
  std::vector<std::pair<std::string, Camera>> cameras;
  for (int sx : {-1, 1})
    for (int sz : {-1, 1})
      cameras.emplace_back("diagonal " + std::to_string(sx) + "1" + std::to_string(sz),
                           look(centre + 2.0 * glm::dvec3(sx, 1, sz), centre, {0, 1, 0}));
  cameras.emplace_back("on axis z", look(centre + glm::dvec3(0, 0, 3), centre, {0, 1, 0}));
  cameras.emplace_back("eye at the centre corner", look(centre, centre + glm::dvec3(1, 1, 1), {0, 1, 0}, 90));
  for (const auto& [name, camera] : cameras)
    for (RenderMode mode : kModes) {
      const FrameCheck cubes = render_and_check(mode, camera, {{box_package(), glm::dmat4(1)}});
      const FrameCheck slabs = render_and_check(mode, camera, {{box_package(), glm::dmat4(1)}}, false, slab);
      SCOPED_TRACE(std::string(to_string(mode)) + ", " + name);
      std::cout << "  " << to_string(mode) << ", " << name << ", slabs: " << slabs << "\n";
      EXPECT_EQ(slabs.non_finite, 0u) << slabs;
      EXPECT_EQ(slabs.extra, 0u) << slabs;
      EXPECT_LE(slabs.max_steps, 3u * (1u << kLevel) + 3u) << slabs;
      // Edge and corner cells only: at most the box's silhouette outline and its visible edges, a few per row.
      EXPECT_LE(slabs.missing, std::size_t(6) * kSize) << slabs;
      EXPECT_EQ(cubes.missing, 0u) << cubes;
    }
}

TEST(NumericalStress, GrazingRaysAlongAVoxelFaceMissNoVoxel) {
  GlContext context;
  const ReferenceObject ref(box_package(), kLevel, glm::dmat4(1));
  const glm::dvec3 centre = ref.centre_world();
  // The top of the box's top voxel layer: the highest occupied cell's upper face.
  int top = 0;
  for (int y = 0; y < ref.n; ++y)
    for (int x = 0; x < ref.n; ++x)
      if (ref.at(x, y, ref.n / 2)) top = std::max(top, y);
  const double y_face = ref.grid.origin[1] + (top + 1) * ref.cell;
  for (double dy : {0.0, -1e-7, 1e-7, -0.5 * ref.cell}) {
    for (double pitch : {0.0, 0.5}) {
      const glm::dvec3 eye(centre.x + 0.1, y_face + dy, centre.z + 3);
      const glm::dvec3 target(centre.x, y_face + dy - 3 * std::tan(glm::radians(pitch)), centre.z);
      for (RenderMode mode : kModes)
        expect_sound(mode, render_and_check(mode, look(eye, target, {0, 1, 0}), {{box_package(), glm::dmat4(1)}}),
                     "grazing the top face, eye " + std::to_string(dy / ref.cell) + " cells off, pitch " +
                         std::to_string(pitch));
    }
  }
}

void eye_on_the_centre_corner(RenderMode mode) {
  GlContext context;
  const glm::dvec3 centre = grid_centre();  // a cell corner, inside the hollow box
  const glm::dvec3 directions[] = {{1, 0, 0}, {-1, 0, 0}, {0, 0, 1}, {0, 0, -1}, {1, 1, 1}, {-1, 0.5, -0.25}};
  for (const auto& d : directions) {
    const Camera camera = look(centre, centre + d, glm::dvec3(0, 1, 0), 90);
    const FrameCheck c = render_and_check(mode, camera, {{box_package(), glm::dmat4(1)}});
    expect_sound(mode, c,
                 "eye at the centre corner looking " + std::to_string(d.x) + "," + std::to_string(d.y) + "," +
                     std::to_string(d.z));
    EXPECT_EQ(c.must_cover, std::size_t(kSize) * kSize) << "the box surrounds the eye";
  }
}

TEST(NumericalStress, AnEyeOnACellCornerInsideTheBoxSeesItsInsideEverywhereRaytrace) {
  eye_on_the_centre_corner(RenderMode::raytrace);
}

// The eye inside the box's proxy: the decimated proxy holds inward-facing triangles folded into its faces, so a ray
// could see a "front" face first and the filter started it past the voxels (33 to 292 pixels per view were empty).
// With the eye possibly inside the proxy the filter starts every ray at the near plane (ssbvb_filter.comp).
TEST(NumericalStress, AnEyeOnACellCornerInsideTheBoxSeesItsInsideEverywhereSsbvb) {
  eye_on_the_centre_corner(RenderMode::ssbvb);
}

void eye_inside_a_voxel(RenderMode mode) {
  GlContext context;
  const ReferenceObject ref(box_package(), kLevel, glm::dmat4(1));
  // The centre of an occupied cell of the box's +z face, in the middle of that face.
  int zmax = 0;
  for (int z = 0; z < ref.n; ++z)
    if (ref.at(ref.n / 2, ref.n / 2, z)) zmax = std::max(zmax, z);
  const glm::dvec3 eye = ref.cell_centre_world(ref.n / 2, ref.n / 2, zmax);
  for (const glm::dvec3& d : {glm::dvec3(0, 0, -1), glm::dvec3(0.3, 0.2, -1), glm::dvec3(1, 0, 0)}) {
    const FrameCheck c = render_and_check(mode, look(eye, eye + d, {0, 1, 0}, 60), {{box_package(), glm::dmat4(1)}},
                                          /*skip_start=*/true);
    expect_sound(mode, c, "eye inside a voxel looking " + std::to_string(d.x) + "," + std::to_string(d.z),
                 /*empty_pixels_checked=*/false);
  }
}

TEST(NumericalStress, AnEyeInsideAVoxelSeesWhatLiesBeyondItRaytrace) {
  eye_inside_a_voxel(RenderMode::raytrace);
}

// The eye's own cube reaches behind the eye: its billboard covers the viewport (billboard.geom). Its rays must
// start at the near plane, not at a folded "front" proxy face beyond the cube, as in the cell-corner case above.
TEST(NumericalStress, AnEyeInsideAVoxelSeesWhatLiesBeyondItSsbvb) {
  eye_inside_a_voxel(RenderMode::ssbvb);
}

TEST(NumericalStress, TinyHugeAndFarObjectsRenderAsAtUnitScale) {
  GlContext context;
  const glm::dvec3 centre = grid_centre();
  const std::pair<const char*, glm::dmat4> placements[] = {
      {"scale 1e-3", glm::scale(glm::dmat4(1), glm::dvec3(1e-3))},
      {"scale 1e6", glm::scale(glm::dmat4(1), glm::dvec3(1e6))},
      {"1e6 from the origin", glm::translate(glm::dmat4(1), glm::dvec3(1e6, -1e6, 1e6))},
      {"scale 1e6 and 1e6 * 1e6 from the origin",
       glm::translate(glm::dmat4(1), glm::dvec3(1e12, 0, -1e12)) * glm::scale(glm::dmat4(1), glm::dvec3(1e6))},
  };
  for (const auto& [name, placement] : placements) {
    const glm::dvec3 c = glm::dvec3(placement * glm::dvec4(centre, 1));
    const double s = std::cbrt(glm::determinant(glm::dmat3(placement)));
    const Camera camera = look(c + s * glm::dvec3(1.3, 0.9, 2.2), c, {0, 1, 0});
    for (RenderMode mode : kModes)
      expect_sound(mode, render_and_check(mode, camera, {{box_package(), placement}}), name);
  }
}

TEST(NumericalStress, FieldsOfViewOf1And170DegreesMissNoVoxel) {
  GlContext context;
  const glm::dvec3 centre = grid_centre();
  const glm::dvec3 direction = glm::normalize(glm::dvec3(0.4, 0.3, 1));
  for (double fov : {1.0, 170.0}) {
    const double distance = 1.2 / std::tan(glm::radians(fov) / 2) + 0.8;
    const Camera camera = look(centre + distance * direction, centre, {0, 1, 0}, fov);
    for (RenderMode mode : kModes)
      expect_sound(mode, render_and_check(mode, camera, {{box_package(), glm::dmat4(1)}}),
                   "fov " + std::to_string(fov));
  }
}

// A box 2 units from the eye and one about 1e6 away in the same frame. A near plane of far * 1e-5 (about 12 here)
// clipped the near box away (688 of its 884 pixels empty in both modes); reversed-Z float depth (camera.h) keeps
// the same relative precision at any distance and allows a near plane of far * 1e-7.
TEST(NumericalStress, ADepthRangeOf1e6KeepsNearAndFarObjectsExact) {
  GlContext context;
  const glm::dvec3 centre = grid_centre();
  // A box 2 units from the eye on the left, and one scaled by 2e5 about 1e6 away on the right.
  const glm::dvec3 eye = centre + glm::dvec3(0, 0, 2.5);
  const glm::dmat4 far = glm::translate(glm::dmat4(1), glm::dvec3(3.5e5, 0, -1e6)) *
                         glm::scale(glm::dmat4(1), glm::dvec3(2e5)) * glm::translate(glm::dmat4(1), -centre);
  const glm::dmat4 near = glm::translate(glm::dmat4(1), glm::dvec3(-0.9, 0, 0));
  const Camera camera = look(eye, eye - glm::dvec3(0, 0, 1), {0, 1, 0}, 60);
  for (RenderMode mode : kModes)
    expect_sound(mode, render_and_check(mode, camera, {{box_package(), near}, {box_package(), far}}),
                 "near at 2, far at 1e6");
}

// ---------------------------------------------------------------------------------------------------------------
// Voxelization

// Separating axis test of a triangle against the closed box [lo, lo + size]^3, in double: 3 box axes, the normal,
// and the 9 edge cross products (written from Akenine-Moeller's paper, not from tools/voxelize).
bool triangle_meets_box(const glm::dvec3 (&v)[3], const glm::dvec3& lo, double size) {
  const glm::dvec3 h(size / 2), c = lo + h;
  const glm::dvec3 p[3] = {v[0] - c, v[1] - c, v[2] - c};
  auto separated = [&](const glm::dvec3& axis) {
    if (axis == glm::dvec3(0)) return false;
    double mn = std::numeric_limits<double>::infinity(), mx = -mn;
    for (const auto& q : p) {
      const double d = glm::dot(q, axis);
      mn = std::min(mn, d);
      mx = std::max(mx, d);
    }
    const double r = h.x * std::abs(axis.x) + h.y * std::abs(axis.y) + h.z * std::abs(axis.z);
    return mn > r || mx < -r;
  };
  const glm::dvec3 e[3] = {p[1] - p[0], p[2] - p[1], p[0] - p[2]};
  for (int a = 0; a < 3; ++a) {
    glm::dvec3 u(0);
    u[a] = 1;
    if (separated(u)) return false;
    for (const auto& edge : e)
      if (separated(glm::cross(u, edge))) return false;
  }
  return !separated(glm::cross(e[0], e[1]));
}

struct VoxelCheck {
  std::size_t voxels = 0, must = 0, missing = 0, extra = 0;
};

// Voxelizes `soup` (on `grid` if given) and compares with the reference: must (boxes shrunk by 1e-9 voxel) and may
// (grown by 1e-9) per triangle over the cells of its bounding box.
VoxelCheck check_voxelization(const TriangleSoup& soup, std::optional<GridTransform> grid,
                              VoxelizeStats* stats = nullptr, std::uint32_t level = kLevel) {
  VoxelizeOptions options;
  options.level = level;
  options.grid = grid;
  const VoxelGridSet grids = voxelize(soup, options, "stress", stats);
  const VoxelSet got = voxel_set(grids);
  const GridTransform& g = grids.grid;
  const int n = 1 << g.finest_level;
  VoxelSet must, may;
  for (std::size_t t = 0; t < soup.triangle_count(); ++t) {
    glm::dvec3 v[3];
    bool finite = true;
    for (int k = 0; k < 3; ++k) {
      const auto& q = soup.corners[3 * t + k];
      for (int a = 0; a < 3; ++a) {
        finite &= std::isfinite(q[a]);
        v[k][a] = (q[a] - g.origin[a]) / g.voxel_size;
      }
    }
    if (!finite) continue;
    if (glm::length(glm::cross(v[1] - v[0], v[2] - v[0])) == 0) continue;  // zero area: skipped, counted
    int lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::max(0, static_cast<int>(std::floor(std::min({v[0][a], v[1][a], v[2][a]}))) - 1);
      hi[a] = std::min(n - 1, static_cast<int>(std::floor(std::max({v[0][a], v[1][a], v[2][a]}))) + 1);
    }
    for (int z = lo[2]; z <= hi[2]; ++z)
      for (int y = lo[1]; y <= hi[1]; ++y)
        for (int x = lo[0]; x <= hi[0]; ++x) {
          const glm::dvec3 cell(x, y, z);
          const double eps = 1e-9;
          if (triangle_meets_box(v, cell + eps, 1 - 2 * eps)) must.insert({x, y, z});
          if (triangle_meets_box(v, cell - eps, 1 + 2 * eps)) may.insert({x, y, z});
        }
  }
  VoxelCheck c;
  c.voxels = got.size();
  c.must = must.size();
  for (const auto& m : must) c.missing += !got.count(m);
  for (const auto& m : got) c.extra += !may.count(m);
  return c;
}

TriangleSoup soup_of(const std::vector<std::array<glm::dvec3, 3>>& triangles) {
  TriangleSoup soup;
  for (const auto& t : triangles)
    for (const auto& p : t) soup.corners.push_back({p.x, p.y, p.z});
  soup.material.assign(triangles.size(), 0);
  soup.materials.push_back(Material{"default", {1, 1, 1}, -1});
  return soup;
}

GridTransform unit_grid() {
  GridTransform g;
  g.finest_level = kLevel;
  g.origin = {0, 0, 0};
  g.voxel_size = 1.0 / (1 << kLevel);
  return g;
}

void expect_conservative(const VoxelCheck& c, const std::string& what) {
  std::cout << "  " << what << ": " << c.voxels << " voxels, reference " << c.must << " must, missing " << c.missing
            << ", extra " << c.extra << "\n";
  EXPECT_EQ(c.missing, 0u) << what;
  EXPECT_EQ(c.extra, 0u) << what;
  EXPECT_GT(c.voxels, 0u) << what;
}

TEST(NumericalStress, SliversNeedlesAndNearDuplicateVerticesAreVoxelizedConservatively) {
  const double q = 1.0 / 64;
  const glm::dvec3 a(0.11, 0.13, 0.17), b(0.87, 0.71, 0.63);
  const glm::dvec3 mid = 0.5 * (a + b), perp = glm::normalize(glm::cross(b - a, glm::dvec3(0, 0, 1)));
  const std::pair<std::string, std::vector<std::array<glm::dvec3, 3>>> cases[] = {
      {"sliver (height 1e-10)", {{a, b, mid + 1e-10 * perp}}},
      {"sliver (height 1e-15)", {{a, b, mid + 1e-15 * perp}}},
      {"needle (two corners 1e-12 apart)", {{a, b, b + glm::dvec3(1e-12, 0, 0)}}},
      {"near-duplicate vertices (a fan with corners 1e-13 apart)",
       {{a, b, glm::dvec3(0.2, 0.9, 0.5)},
        {a + glm::dvec3(1e-13), glm::dvec3(0.2, 0.9, 0.5), glm::dvec3(0.9, 0.1, 0.3)},
        {b - glm::dvec3(1e-13, 0, 0), glm::dvec3(0.9, 0.1, 0.3), a}}},
      {"in a cell face (z = 32/64)",
       {{glm::dvec3(0.1, 0.1, 32 * q), glm::dvec3(0.9, 0.2, 32 * q), glm::dvec3(0.3, 0.9, 32 * q)}}},
      {"in a cell face (x = 17/64), edges along cell edges",
       {{glm::dvec3(17 * q, 8 * q, 8 * q), glm::dvec3(17 * q, 40 * q, 8 * q), glm::dvec3(17 * q, 8 * q, 40 * q)}}},
      {"along a cell edge line (a sliver on x = y = 20/64)",
       {{glm::dvec3(20 * q, 20 * q, 0.1), glm::dvec3(20 * q, 20 * q, 0.9), glm::dvec3(20 * q + 1e-12, 20 * q, 0.5)}}},
      {"corners on cell corners",
       {{glm::dvec3(8 * q), glm::dvec3(40 * q, 8 * q, 8 * q), glm::dvec3(8 * q, 40 * q, 40 * q)}}},
      {"inside one cell",
       {{glm::dvec3(10.2 * q, 10.3 * q, 10.4 * q), glm::dvec3(10.7 * q, 10.3 * q, 10.4 * q),
         glm::dvec3(10.2 * q, 10.8 * q, 10.6 * q)}}},
      {"touching a cell only at a vertex",
       {{glm::dvec3(30 * q, 30 * q, 30 * q), glm::dvec3(29.5 * q, 29.2 * q, 29.9 * q),
         glm::dvec3(29.1 * q, 29.8 * q, 29.3 * q)}}},
  };
  for (const auto& [name, triangles] : cases) {
    SCOPED_TRACE(name);
    expect_conservative(check_voxelization(soup_of(triangles), unit_grid()), name);
  }
  // 300 random slivers and needles of thickness 1e-4 .. 1e-14 voxel.
  std::mt19937_64 random(8);
  std::uniform_real_distribution<double> unit(0.02, 0.98), exponent(-14, -4);
  std::vector<std::array<glm::dvec3, 3>> slivers;
  for (int i = 0; i < 300; ++i) {
    const glm::dvec3 p(unit(random), unit(random), unit(random)), r(unit(random), unit(random), unit(random));
    const glm::dvec3 dir = glm::normalize(glm::dvec3(unit(random), unit(random), unit(random)) - 0.5);
    const double thin = std::pow(10.0, exponent(random)) * q;
    slivers.push_back(i % 2 ? std::array{p, r, 0.5 * (p + r) + thin * dir} : std::array{p, r, r + thin * dir});
  }
  expect_conservative(check_voxelization(soup_of(slivers), unit_grid()), "300 random slivers and needles");
}

TEST(NumericalStress, CoordinatesNearTheFloatLimitsAreVoxelizedConservativelyOrRefused) {
  const double big = 3.0e38, tiny = 1.0e-38;
  const std::pair<std::string, std::vector<std::array<glm::dvec3, 3>>> cases[] = {
      {"corners at 3e38",
       {{glm::dvec3(big, 0, 0), glm::dvec3(0, big, 0), glm::dvec3(0, 0, big)},
        {glm::dvec3(-big, -big, 0), glm::dvec3(big, 0, -big), glm::dvec3(0, big, big)}}},
      {"a triangle 1e-38 across",
       {{glm::dvec3(tiny, 0, 0), glm::dvec3(0, tiny, 0), glm::dvec3(0, 0, tiny)},
        {glm::dvec3(0), glm::dvec3(tiny, tiny, 0), glm::dvec3(0, tiny, tiny)}}},
      {"1e300 (beyond float)", {{glm::dvec3(1e300, 0, 0), glm::dvec3(0, 1e300, 0), glm::dvec3(0, 0, 1e300)}}},
      {"a unit triangle 1e15 from the origin",
       {{glm::dvec3(1e15, 1e15, 1e15), glm::dvec3(1e15 + 1, 1e15, 1e15), glm::dvec3(1e15, 1e15 + 1, 1e15 + 0.5)}}},
  };
  for (const auto& [name, triangles] : cases) {
    SCOPED_TRACE(name);
    try {
      expect_conservative(check_voxelization(soup_of(triangles), std::nullopt), name);
    } catch (const Error& e) {
      std::cout << "  " << name << ": refused: " << e.what() << "\n";
      EXPECT_EQ(e.kind(), ErrorKind::bad_input) << e.what();
    }
  }
  // Non-finite corners beside finite ones: skipped and counted, the rest voxelized conservatively.
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  VoxelizeStats stats;
  expect_conservative(
      check_voxelization(soup_of({{glm::dvec3(0.1), glm::dvec3(0.9, 0.1, 0.1), glm::dvec3(0.1, 0.9, 0.5)},
                                  {glm::dvec3(inf, 0, 0), glm::dvec3(0.5), glm::dvec3(0.2)},
                                  {glm::dvec3(0.3), glm::dvec3(nan, 0.1, 0.1), glm::dvec3(0.7)}}),
                         std::nullopt, &stats),
      "with NaN and Inf corners");
  EXPECT_EQ(stats.skipped_non_finite, 2u);
}

}  // namespace
}  // namespace vxp::test
