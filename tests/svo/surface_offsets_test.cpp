// Sub-voxel accuracy (issue 26): through a converted package, every point's foot point c + d n lies on the analytic
// surface the mesh approximates, within a bound stated from first principles:
//
//   rounding of d (half a step, 0.0035 cells) + the normal at rest (12 bits: 0.065 degrees over half a diagonal,
//   0.001 cells) + the mesh's own distance from the analytic surface (measured here, over its face centres)
//   + curvature: the surface in a cell of diameter D = sqrt(3) bends away from a plane by D^2 / (8 rho) at the
//   centroid, by t^2 / (2 rho) at the foot point t <= sqrt(3)/2 along the plane, and the mean normal tilts by up to
//   D / rho over t: (3/8 + 3/8 + 3/2) / rho = 2.25 / rho cells, rho the smallest radius of curvature in cells.
//
// At coarser levels the same bound holds in that level's cells (rho in its cells), with the finest level's error
// carried up in finest cells. Offsets also survive the package (read_lod_level), and inspect --verify checks them.
#include <gtest/gtest.h>

#include <cmath>

#include "../voxelize/analytic_meshes.h"
#include "test_support.h"
#include "tools/convert/convert.h"
#include "tools/inspect/inspect.h"
#include "vxp/formats/error.h"
#include "vxp/formats/metadata.h"
#include "vxp/formats/package_reader.h"
#include "vxp/formats/package_writer.h"
#include "vxp/formats/surface_offsets.h"

using namespace vxp;

namespace {

struct Shape {
  std::string name;
  TriangleSoup soup;
  std::function<double(const glm::dvec3&)> distance;  // signed distance to the analytic surface, object units
  double smallest_radius;                             // of curvature, object units
};

Shape sphere() {
  const glm::dvec3 centre(0.1, -0.2, 0.3);
  return {"sphere", test::icosphere(centre, 1.0, 6),
          [centre](const glm::dvec3& p) { return glm::length(p - centre) - 1.0; }, 1.0};
}

Shape torus() {
  const double major = 1.0, minor = 0.35;
  return {"torus", test::torus(major, minor, 256, 128),
          [=](const glm::dvec3& p) { return std::hypot(std::hypot(p.x, p.y) - major, p.z) - minor; }, minor};
}

// The mesh's largest distance from its analytic surface, over its face centres (where a chord is deepest).
double mesh_deviation(const Shape& shape) {
  double worst = 0;
  for (std::size_t t = 0; t < shape.soup.triangle_count(); ++t) {
    glm::dvec3 c(0.0);
    for (int k = 0; k < 3; ++k)
      c += glm::dvec3(shape.soup.corners[3 * t + k][0], shape.soup.corners[3 * t + k][1],
                      shape.soup.corners[3 * t + k][2]);
    worst = std::max(worst, std::abs(shape.distance(c / 3.0)));
  }
  return worst;
}

struct LevelError {
  double worst_cells = 0, bound_cells = 0;
  std::size_t points = 0;
};

// Foot points of every point of `level` against the analytic surface, in that level's cells.
LevelError foot_point_error(const PackageReader& reader, const Shape& shape, std::uint32_t level,
                            double finest_error_cells) {
  const Metadata m = read_metadata(reader);
  const LodLevel points = read_lod_level(reader, level);
  EXPECT_EQ(points.surface_offsets.size(), points.records.size());
  const double cell = m.grid.voxel_size * std::ldexp(1.0, static_cast<int>(m.grid.finest_level - level));
  const double rho = shape.smallest_radius / cell;
  const double chord = mesh_deviation(shape) / cell;
  LevelError e;
  e.points = points.records.size();
  e.bound_cells = 0.0035 + 0.001 + chord + 2.25 / rho +
                  finest_error_cells * std::ldexp(1.0, -static_cast<int>(m.grid.finest_level - level));
  for (std::size_t i = 0; i < points.records.size(); ++i) {
    const glm::dvec3 foot = surface_point(points.records[i], points.surface_offsets[i]);  // level cells
    const glm::dvec3 object = glm::dvec3(m.grid.origin[0], m.grid.origin[1], m.grid.origin[2]) + foot * cell;
    e.worst_cells = std::max(e.worst_cells, std::abs(shape.distance(object)) / cell);
  }
  return e;
}

void expect_foot_points_on_the_surface(const Shape& shape, std::uint32_t level, std::uint32_t coarsest) {
  const auto path = test::scratch_dir() / (shape.name + ".vxp");
  ConversionParameters parameters;
  parameters.level = level;
  convert_soup(shape.soup, shape.name, path, parameters);
  const PackageReader reader(path);
  const LevelError finest = foot_point_error(reader, shape, level, 0);
  std::cout << "  " << shape.name << " level " << level << ": " << finest.points << " points, worst "
            << finest.worst_cells << " cells, bound " << finest.bound_cells << "\n";
  EXPECT_LE(finest.worst_cells, finest.bound_cells);
  for (std::uint32_t l = level; l-- > coarsest;) {
    const LevelError e = foot_point_error(reader, shape, l, finest.bound_cells);
    std::cout << "  " << shape.name << " level " << l << ": " << e.points << " points, worst " << e.worst_cells
              << " cells, bound " << e.bound_cells << "\n";
    EXPECT_LE(e.worst_cells, e.bound_cells) << "level " << l;
  }
}

}  // namespace

// Level 8: about 126 cells across the sphere's radius; coarser levels down to 16 cells across it.
TEST(SurfaceOffsets, EverySphereFootPointLiesOnTheSphereWithinTheStatedBound) {
  expect_foot_points_on_the_surface(sphere(), 8, 5);
}

// The torus's tube (radius 0.35) is the tighter curvature: 33 cells across at level 8, 8 at level 6.
TEST(SurfaceOffsets, EveryTorusFootPointLiesOnTheTorusWithinTheStatedBound) {
  expect_foot_points_on_the_surface(torus(), 8, 6);
}

// Without offsets the cell centres lie up to half a diagonal off: the bound above is a real gain.
TEST(SurfaceOffsets, FootPointsAreFarCloserThanCellCentres) {
  const Shape shape = sphere();
  const auto path = test::scratch_dir() / "s.vxp";
  ConversionParameters parameters;
  parameters.level = 7;
  convert_soup(shape.soup, shape.name, path, parameters);
  const PackageReader reader(path);
  const Metadata m = read_metadata(reader);
  const LodLevel points = read_lod_level(reader, 7);
  double centre_sum = 0, foot_sum = 0;
  for (std::size_t i = 0; i < points.records.size(); ++i) {
    const PointRecord& r = points.records[i];
    const glm::dvec3 origin(m.grid.origin[0], m.grid.origin[1], m.grid.origin[2]);
    centre_sum += std::abs(shape.distance(origin + glm::dvec3(r.x + 0.5, r.y + 0.5, r.z + 0.5) * m.grid.voxel_size));
    foot_sum += std::abs(shape.distance(origin + surface_point(r, points.surface_offsets[i]) * m.grid.voxel_size));
  }
  const double n = static_cast<double>(points.records.size()) * m.grid.voxel_size;
  std::cout << "  mean distance from the sphere: cell centres " << centre_sum / n << " cells, foot points "
            << foot_sum / n << " cells\n";
  EXPECT_LT(foot_sum, 0.1 * centre_sum);
}

TEST(SurfaceOffsets, InspectVerifyChecksTheSectionAndStaleOffsetsReadAsAbsent) {
  const auto dir = test::scratch_dir();
  ConversionParameters parameters;
  parameters.level = 5;
  convert_soup(test::icosphere({0, 0, 0}, 1.0, 3), "sphere", dir / "good.vxp", parameters);
  const PackageReader good(dir / "good.vxp");
  EXPECT_GT(verify_package(good), 0u);
  EXPECT_EQ(read_surface_offsets(good, 5).size(), good.find(pkg::SectionKind::lod_points, 5)->item_count);

  // A copy whose offsets of level 5 name other points (as a tool that rewrote lod_points without knowing
  // offsets would leave them), and one whose offsets hold one point too few.
  auto rewrite = [&](const std::filesystem::path& out, auto&& offsets_of_level5) {
    PackageWriter writer(out);
    writer.copy_from(
        good, [](const SectionInfo& s) { return !(s.kind == pkg::SectionKind::surface_offsets && s.level == 5); });
    offsets_of_level5(writer);
    writer.commit();
  };
  const std::uint64_t points = good.find(pkg::SectionKind::lod_points, 5)->item_count;
  const std::uint64_t checksum = good.find(pkg::SectionKind::lod_points, 5)->checksum;
  const std::vector<std::int8_t> offsets = read_surface_offsets(good, 5);
  rewrite(dir / "stale.vxp", [&](PackageWriter& w) { write_surface_offsets(w, 5, offsets, checksum + 1); });
  rewrite(dir / "short.vxp",
          [&](PackageWriter& w) { write_surface_offsets(w, 5, std::span(offsets).first(points - 1), checksum); });
  {
    const PackageReader stale(dir / "stale.vxp");
    EXPECT_TRUE(read_surface_offsets(stale, 5).empty());
    EXPECT_EQ(read_lod_level(stale, 5).records.size(), points);
    try {
      verify_package(stale);
      ADD_FAILURE() << "stale offsets verified";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("surface_offsets[5]"), std::string::npos) << e.what();
    }
  }
  const PackageReader short_offsets(dir / "short.vxp");
  EXPECT_THROW(read_surface_offsets(short_offsets, 5), Error);
  EXPECT_THROW(verify_package(short_offsets), Error);
}
