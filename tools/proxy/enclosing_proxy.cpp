#include "enclosing_proxy.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/TopologyToLevelSet.h>
#include <openvdb/tools/VolumeToMesh.h>

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "enclosure_check.h"
#include "level_occupancy.h"
#include "vxp/formats/error.h"
#include "vxp/formats/lod_points.h"

namespace vxp {

namespace {

// Occupied cells of level c as a dense bitmap (c <= 8: at most 16 M bits).
struct Occupancy {
  std::uint32_t cells = 0;
  std::vector<bool> bits;
  std::vector<glm::u32vec3> list;
  bool at(int x, int y, int z) const {
    if (x < 0 || y < 0 || z < 0 || x >= int(cells) || y >= int(cells) || z >= int(cells)) return false;
    return bits[(std::size_t(z) * cells + y) * cells + x];
  }
};

Occupancy occupancy_of(std::span<const std::uint64_t> codes, std::uint32_t level) {
  Occupancy o;
  o.cells = 1u << level;
  o.bits.assign(std::size_t(o.cells) * o.cells * o.cells, false);
  for (const std::uint64_t code : codes) {
    const glm::u32vec3 c = morton_decode(code);
    o.bits[(std::size_t(c.z) * o.cells + c.y) * o.cells + c.x] = true;
    o.list.push_back(c);
  }
  return o;
}

// The occupied cells as ascending Morton codes.
std::vector<std::uint64_t> codes_of(const Occupancy& o) {
  std::vector<std::uint64_t> codes;
  codes.reserve(o.list.size());
  for (const auto& c : o.list) codes.push_back(morton_code(c.x, c.y, c.z));
  std::sort(codes.begin(), codes.end());
  return codes;
}

// Fills the cells that no 6-connected path of empty cells joins to the outside of the grid (the inside of
// a closed surface), so that the proxy is one solid with no inner cavity surface to rasterize.
void fill_interior(Occupancy& o) {
  const int n = static_cast<int>(o.cells);
  std::vector<bool> outside(o.bits.size(), false);
  std::vector<glm::ivec3> stack;
  auto index = [n](int x, int y, int z) { return (std::size_t(z) * n + y) * n + x; };
  auto push = [&](int x, int y, int z) {
    if (x < 0 || y < 0 || z < 0 || x >= n || y >= n || z >= n) return;
    const std::size_t i = index(x, y, z);
    if (o.bits[i] || outside[i]) return;
    outside[i] = true;
    stack.push_back({x, y, z});
  };
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) {
      push(a, b, 0), push(a, b, n - 1), push(a, 0, b), push(a, n - 1, b), push(0, a, b), push(n - 1, a, b);
    }
  while (!stack.empty()) {
    const glm::ivec3 c = stack.back();
    stack.pop_back();
    push(c.x + 1, c.y, c.z), push(c.x - 1, c.y, c.z), push(c.x, c.y + 1, c.z);
    push(c.x, c.y - 1, c.z), push(c.x, c.y, c.z + 1), push(c.x, c.y, c.z - 1);
  }
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x)
        if (!o.bits[index(x, y, z)] && !outside[index(x, y, z)]) {
          o.bits[index(x, y, z)] = true;
          o.list.push_back({std::uint32_t(x), std::uint32_t(y), std::uint32_t(z)});
        }
}

// Box dilation (grow = true) or erosion by k cells on every axis, separably: a cell is set after dilation if a set
// cell lies within k along each axis in turn (the Chebyshev ball), after erosion if every such cell is set. Cells
// outside the grid are empty.
void morph(Occupancy& o, int k, bool grow) {
  const int n = static_cast<int>(o.cells);
  auto index = [n](int x, int y, int z) { return (std::size_t(z) * n + y) * n + x; };
  std::vector<bool> line(static_cast<std::size_t>(n), false);
  for (int axis = 0; axis < 3; ++axis)
    for (int b = 0; b < n; ++b)
      for (int a = 0; a < n; ++a) {
        auto at = [&](int i) { return axis == 0 ? index(i, a, b) : axis == 1 ? index(a, i, b) : index(a, b, i); };
        for (int i = 0; i < n; ++i) line[std::size_t(i)] = o.bits[at(i)];
        // Running count of set cells in the window [i - k, i + k].
        int count = 0;
        for (int i = 0; i < std::min(k, n); ++i) count += line[std::size_t(i)];
        for (int i = 0; i < n; ++i) {
          if (i + k < n) count += line[std::size_t(i + k)];
          if (i - k - 1 >= 0) count -= line[std::size_t(i - k - 1)];
          const int window = std::min(i + k, n - 1) - std::max(i - k, 0) + 1;
          o.bits[at(i)] = grow ? count > 0 : (count == window && i - k >= 0 && i + k < n);
        }
      }
}

void rebuild_list(Occupancy& o) {
  o.list.clear();
  const int n = static_cast<int>(o.cells);
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x)
        if (o.bits[(std::size_t(z) * n + y) * n + x])
          o.list.push_back({std::uint32_t(x), std::uint32_t(y), std::uint32_t(z)});
}

// What the meshed proxy of a level encloses, from its occupied cells O: the closing of O by `closing` cells with
// the inside filled between (dilate, fill what no empty path joins to the outside, erode), so that holes in a
// scanned shell up to 2 x closing cells wide are sealed and the proxy is one solid with no inner cavity surface
// to rasterize; and the cells enclosed by the dilated shell, which lie at least closing + 1 cells inside O
// (interior_cells).
struct Solid {
  Occupancy closed;
  Occupancy interior;
};

Solid solid_of(std::span<const std::uint64_t> codes, std::uint32_t level, std::uint32_t closing) {
  const Occupancy occupied = occupancy_of(codes, level);
  Occupancy dilated = occupied;
  morph(dilated, int(closing), true);
  Occupancy filled = dilated;
  fill_interior(filled);
  Solid solid;
  solid.interior = filled;
  for (std::size_t i = 0; i < filled.bits.size(); ++i) solid.interior.bits[i] = filled.bits[i] && !dilated.bits[i];
  rebuild_list(solid.interior);
  solid.closed = filled;
  morph(solid.closed, int(closing), false);
  for (std::size_t i = 0; i < occupied.bits.size(); ++i)
    if (occupied.bits[i]) solid.closed.bits[i] = true;
  rebuild_list(solid.closed);
  return solid;
}

// Meshes the dilated occupancy: a closed mesh in normalized coordinates. `adaptivity` (volumeToMesh's, 0..1) merges
// the cells of flat regions into larger polygons.
ProxyMesh mesh_occupancy(const Occupancy& o, std::uint32_t margin, double adaptivity) {
  const double h = 2.0 / o.cells;
  auto mask = openvdb::MaskGrid::create();
  auto transform = openvdb::math::Transform::createLinearTransform(h);
  transform->postTranslate(openvdb::Vec3d(-1.0 + h / 2));  // index i is the centre of cell i
  mask->setTransform(transform);
  auto accessor = mask->getAccessor();
  for (const auto& c : o.list) accessor.setValueOn(openvdb::Coord(int(c.x), int(c.y), int(c.z)));
  const auto sdf = openvdb::tools::topologyToLevelSet(*mask, /*halfWidth=*/3, /*closingSteps=*/0,
                                                      /*dilation=*/static_cast<int>(margin));
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> triangles;
  std::vector<openvdb::Vec4I> quads;
  openvdb::tools::volumeToMesh(*sdf, points, triangles, quads, /*isovalue=*/0.0, adaptivity);
  ProxyMesh mesh;
  for (const auto& p : points) mesh.positions.push_back({p.x(), p.y(), p.z()});
  for (const auto& t : triangles) mesh.triangles.push_back({t.x(), t.y(), t.z()});
  for (const auto& q : quads) {
    mesh.triangles.push_back({q[0], q[1], q[2]});
    mesh.triangles.push_back({q[0], q[2], q[3]});
  }
  return mesh;
}

void orient_outward(ProxyMesh& mesh) {
  if (signed_volume(mesh) < 0)
    for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
}

}  // namespace

double winding_number(const ProxyMesh& mesh, const std::array<double, 3>& q) {
  double total = 0;
  const glm::dvec3 p(q[0], q[1], q[2]);
  for (const auto& t : mesh.triangles) {
    const auto& A = mesh.positions[t[0]];
    const auto& B = mesh.positions[t[1]];
    const auto& C = mesh.positions[t[2]];
    const glm::dvec3 a = glm::dvec3(A[0], A[1], A[2]) - p, b = glm::dvec3(B[0], B[1], B[2]) - p,
                     c = glm::dvec3(C[0], C[1], C[2]) - p;
    const double la = glm::length(a), lb = glm::length(b), lc = glm::length(c);
    const double numerator = glm::dot(a, glm::cross(b, c));
    const double denominator = la * lb * lc + glm::dot(a, b) * lc + glm::dot(a, c) * lb + glm::dot(b, c) * la;
    total += 2.0 * std::atan2(numerator, denominator);  // solid angle (Van Oosterom & Strackee 1983)
  }
  return total / (4.0 * M_PI);
}

double signed_volume(const ProxyMesh& mesh) {
  double volume = 0;
  for (const auto& t : mesh.triangles) {
    const auto& a = mesh.positions[t[0]];
    const auto& b = mesh.positions[t[1]];
    const auto& c = mesh.positions[t[2]];
    volume +=
        glm::dot(glm::dvec3(a[0], a[1], a[2]), glm::cross(glm::dvec3(b[0], b[1], b[2]), glm::dvec3(c[0], c[1], c[2])));
  }
  return volume / 6.0;
}

std::vector<std::uint64_t> interior_cells(std::span<const std::uint64_t> codes, std::uint32_t level,
                                          std::uint32_t closing) {
  if (level > 8) throw Error(ErrorKind::usage, "interior cells are found up to level 8, not " + std::to_string(level));
  return codes_of(solid_of(codes, level, closing).interior);
}

ProxyMesh build_meshed_proxy(std::span<const std::uint64_t> codes, std::uint32_t level, const ProxyOptions& options,
                             MeshedProxyReport* report) {
  if (codes.empty()) throw Error(ErrorKind::bad_input, "level " + std::to_string(level) + " has no voxels to enclose");
  if (level > 8) throw Error(ErrorKind::usage, "a meshed proxy is at most level 8, not " + std::to_string(level));
  const Occupancy occupancy = solid_of(codes, level, options.closing).closed;
  const std::vector<std::uint64_t> filled_codes = codes_of(occupancy);
  const LevelOccupancy filled(level, filled_codes);
  // Adaptive meshing first: it leaves the decimation 3.5 to 8.5 times fewer triangles (an axis-aligned box at
  // level 6: 42,800 uniform, 5,030 adaptive). Where the adaptive mesh cuts into a cell, the uniform one is tried
  // at the same margin before the margin grows.
  std::vector<double> adaptivities = {options.mesh_adaptivity};
  if (options.mesh_adaptivity > 0) adaptivities.push_back(0.0);
  for (std::uint32_t margin = std::max(1u, options.margin); margin <= options.margin + 3; ++margin)
    for (const double adaptivity : adaptivities) {
      ProxyMesh full = mesh_occupancy(occupancy, margin, adaptivity);
      orient_outward(full);
      if (!check_enclosure(full, filled).encloses()) continue;
      DecimationReport decimation;
      ProxyMesh proxy = options.target_triangles > 0 && full.triangles.size() > options.target_triangles
                            ? decimate_enclosing(full, filled, options.target_triangles, &decimation)
                            : full;
      if (decimation.triangles_before == 0) decimation.triangles_before = decimation.triangles = full.triangles.size();
      decimation.target_met = options.target_triangles == 0 || proxy.triangles.size() <= options.target_triangles;
      if (report) {
        report->level = level;
        report->margin = margin;
        report->mesh_adaptivity = adaptivity;
        report->triangles_meshed = full.triangles.size();
        report->decimation = decimation;
      }
      return proxy;
    }
  throw Error(ErrorKind::environment, "could not mesh an enclosing proxy of level " + std::to_string(level) +
                                          " (margin up to " + std::to_string(options.margin + 3) + " cells)");
}

}  // namespace vxp
