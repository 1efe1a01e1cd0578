#include "enclosing_proxy.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/TopologyToLevelSet.h>
#include <openvdb/tools/VolumeToMesh.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModHausdorffT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>

#include <glm/geometric.hpp>

#include "tools/voxelize/triangle_box.h"
#include "vxp/formats/error.h"

namespace vxp {

namespace {

using DecimationMesh = OpenMesh::TriMesh_ArrayKernelT<>;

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

Occupancy occupancy_of(std::span<const PointRecord> points, std::uint32_t level, std::uint32_t c) {
  Occupancy o;
  o.cells = 1u << c;
  o.bits.assign(std::size_t(o.cells) * o.cells * o.cells, false);
  const std::uint32_t shift = level - c;
  for (const auto& p : points) {
    const std::uint32_t x = p.x >> shift, y = p.y >> shift, z = p.z >> shift;
    const std::size_t i = (std::size_t(z) * o.cells + y) * o.cells + x;
    if (!o.bits[i]) {
      o.bits[i] = true;
      o.list.push_back({x, y, z});
    }
  }
  return o;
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

// One occupied cell of each 26-connected component of the occupancy.
std::vector<glm::u32vec3> component_representatives(const Occupancy& o) {
  const int n = static_cast<int>(o.cells);
  std::vector<bool> seen(o.bits.size(), false);
  std::vector<glm::u32vec3> representatives;
  std::vector<glm::ivec3> stack;
  auto index = [n](int x, int y, int z) { return (std::size_t(z) * n + y) * n + x; };
  for (const auto& start : o.list) {
    if (seen[index(start.x, start.y, start.z)]) continue;
    representatives.push_back(start);
    seen[index(start.x, start.y, start.z)] = true;
    stack.push_back(glm::ivec3(start));
    while (!stack.empty()) {
      const glm::ivec3 c = stack.back();
      stack.pop_back();
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int x = c.x + dx, y = c.y + dy, z = c.z + dz;
            if (!o.at(x, y, z) || seen[index(x, y, z)]) continue;
            seen[index(x, y, z)] = true;
            stack.push_back({x, y, z});
          }
    }
  }
  return representatives;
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

ProxyMesh decimate(const ProxyMesh& input, std::uint32_t target, double tolerance) {
  DecimationMesh mesh;
  std::vector<DecimationMesh::VertexHandle> v;
  for (const auto& p : input.positions) v.push_back(mesh.add_vertex(DecimationMesh::Point(p[0], p[1], p[2])));
  for (const auto& t : input.triangles) mesh.add_face(v[t[0]], v[t[1]], v[t[2]]);
  OpenMesh::Decimater::DecimaterT<DecimationMesh> decimater(mesh);
  OpenMesh::Decimater::ModQuadricT<DecimationMesh>::Handle quadric;
  OpenMesh::Decimater::ModHausdorffT<DecimationMesh>::Handle hausdorff;
  decimater.add(quadric);
  decimater.module(quadric).unset_max_err();
  decimater.add(hausdorff);
  decimater.module(hausdorff).set_tolerance(static_cast<float>(tolerance));
  decimater.initialize();
  decimater.decimate_to_faces(0, target);
  mesh.garbage_collection();
  ProxyMesh out;
  for (auto vh : mesh.vertices()) {
    const auto p = mesh.point(vh);
    out.positions.push_back({p[0], p[1], p[2]});
  }
  for (auto fh : mesh.faces()) {
    std::array<std::uint32_t, 3> t{};
    int i = 0;
    for (auto vh : mesh.fv_range(fh)) t[i++] = static_cast<std::uint32_t>(vh.idx());
    out.triangles.push_back(t);
  }
  return out;
}

// Exact enclosure of the occupied level-c cells (see the header).
bool encloses(const ProxyMesh& mesh, const Occupancy& o) {
  if (!is_closed_and_consistently_oriented(mesh)) return false;
  const double scale = o.cells / 2.0;  // normalized -> cell units
  std::atomic<bool> touches{false};
  tbb::parallel_for(std::size_t(0), mesh.triangles.size(), [&](std::size_t i) {
    if (touches) return;
    glm::dvec3 c[3];
    for (int k = 0; k < 3; ++k) {
      const auto& p = mesh.positions[mesh.triangles[i][k]];
      c[k] = (glm::dvec3(p[0], p[1], p[2]) + 1.0) * scale;
    }
    const voxelize_detail::TriangleAxes axes(c[0], c[1], c[2]);
    const glm::dvec3 lo = glm::min(c[0], glm::min(c[1], c[2])), hi = glm::max(c[0], glm::max(c[1], c[2]));
    for (int z = int(std::floor(lo.z)) - 1; z <= int(std::floor(hi.z)); ++z)
      for (int y = int(std::floor(lo.y)) - 1; y <= int(std::floor(hi.y)); ++y)
        for (int x = int(std::floor(lo.x)) - 1; x <= int(std::floor(hi.x)); ++x)
          if (o.at(x, y, z) && x + 1 >= lo.x && x <= hi.x && y + 1 >= lo.y && y <= hi.y && z + 1 >= lo.z && z <= hi.z &&
              axes.overlaps(glm::dvec3(x + 0.5, y + 0.5, z + 0.5), 0.5))
            touches = true;
  });
  if (touches) return false;
  // No triangle meets an occupied (closed) cell, so each connected set of occupied cells lies wholly on one
  // side of the surface: one winding number per component decides it.
  const auto representatives = component_representatives(o);
  std::atomic<bool> outside{false};
  tbb::parallel_for(std::size_t(0), representatives.size(), [&](std::size_t i) {
    if (outside) return;
    const auto& c = representatives[i];
    const std::array<double, 3> centre = {(c.x + 0.5) / scale - 1, (c.y + 0.5) / scale - 1, (c.z + 0.5) / scale - 1};
    if (winding_number(mesh, centre) < 0.5) outside = true;
  });
  return !outside;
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

bool is_closed_and_consistently_oriented(const ProxyMesh& mesh) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k)
      if (++directed[{t[k], t[(k + 1) % 3]}] > 1) return false;  // an edge used twice the same way
  for (const auto& [edge, count] : directed)
    if (!directed.count({edge.second, edge.first})) return false;  // a border edge
  return !mesh.triangles.empty();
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

ProxyMesh build_enclosing_proxy(std::span<const PointRecord> points, std::uint32_t level, const ProxyOptions& options,
                                ProxyReport* report) {
  if (points.empty()) throw Error(ErrorKind::bad_input, "the package has no voxels to enclose");
  const std::uint32_t c = std::min({options.proxy_level, level, 8u});
  Occupancy occupancy = occupancy_of(points, level, c);
  fill_interior(occupancy);
  const double cell = 2.0 / occupancy.cells;
  // Adaptive meshing first: it leaves the decimater 3.5 to 8.5 times fewer triangles (an axis-aligned box at proxy
  // level 6: 42,800 uniform, 5,030 adaptive), which is most of this stage's time, since the Hausdorff bound re-checks
  // every collapsed point at each collapse. Where the adaptive mesh cuts into an occupied cell, the uniform one is
  // tried at the same margin before the margin grows.
  std::vector<double> adaptivities = {options.mesh_adaptivity};
  if (options.mesh_adaptivity > 0) adaptivities.push_back(0.0);
  for (std::uint32_t margin = std::max(1u, options.margin); margin <= options.margin + 3; ++margin)
    for (const double adaptivity : adaptivities) {
      ProxyMesh full = mesh_occupancy(occupancy, margin, adaptivity);
      orient_outward(full);
      if (!encloses(full, occupancy)) continue;
      ProxyMesh best = full;
      bool decimated = false;
      if (options.target_triangles > 0 && full.triangles.size() > options.target_triangles)
        for (double tolerance : {0.5 * cell * margin, 0.25 * cell * margin}) {
          ProxyMesh reduced = decimate(full, options.target_triangles, tolerance);
          orient_outward(reduced);
          if (encloses(reduced, occupancy)) {
            best = std::move(reduced);
            decimated = true;
            break;
          }
        }
      if (report) {
        report->proxy_level = c;
        report->margin = margin;
        report->mesh_adaptivity = adaptivity;
        report->triangles_before_decimation = full.triangles.size();
        report->triangles = best.triangles.size();
        report->volume = signed_volume(best);
        report->decimated = decimated;
      }
      return best;
    }
  throw Error(ErrorKind::environment,
              "could not build an enclosing proxy (margin up to " + std::to_string(options.margin + 3) + " cells)");
}

}  // namespace vxp
