#include "enclosure_check.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <limits>

#include <glm/geometric.hpp>

namespace vxp {

namespace {

// ---- Part 2: triangles against occupied cells -------------------------------------------------------------

// A convex polygon: a triangle clipped by at most four planes (7 corners; room for rounding to add a few).
struct Polygon {
  std::array<glm::dvec3, 16> v;
  int n = 0;
};

// The part of `in` where side * (p[axis] - bound) >= 0.
void clip_half(const Polygon& in, int axis, double bound, double side, Polygon& out) {
  out.n = 0;
  for (int i = 0; i < in.n && out.n + 2 <= int(out.v.size()); ++i) {
    const glm::dvec3& p = in.v[i];
    const glm::dvec3& q = in.v[(i + 1) % in.n];
    const double dp = side * (p[axis] - bound), dq = side * (q[axis] - bound);
    if (dp >= 0) out.v[out.n++] = p;
    if ((dp < 0 && dq > 0) || (dp > 0 && dq < 0)) out.v[out.n++] = p + (q - p) * (dp / (dp - dq));
  }
}

}  // namespace

// Cells are visited as runs along the axis the triangle is most nearly parallel to, so that there are few runs
// (about its area times the smallest normal component, plus its perimeter).
bool triangle_touches_cells(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c,
                            const LevelOccupancy& occupancy, LevelOccupancy::Accessor& accessor) {
  const double e = kClearanceCells;
  const int n = static_cast<int>(occupancy.cells_per_axis());
  const glm::dvec3 normal = glm::abs(glm::cross(b - a, c - a));
  const int run = normal.x <= normal.y && normal.x <= normal.z ? 0 : (normal.y <= normal.z ? 1 : 2);
  const int u = (run + 1) % 3, v = (run + 2) % 3;
  Polygon triangle, across_u, scratch;
  triangle.v = {a, b, c};
  triangle.n = 3;
  const double u_lo = std::min({a[u], b[u], c[u]}), u_hi = std::max({a[u], b[u], c[u]});
  const int iu0 = std::max(0, int(std::ceil(u_lo - e - 1))), iu1 = std::min(n - 1, int(std::floor(u_hi + e)));
  for (int iu = iu0; iu <= iu1; ++iu) {
    clip_half(triangle, u, iu - e, 1.0, scratch);
    clip_half(scratch, u, iu + 1 + e, -1.0, across_u);
    if (across_u.n == 0) continue;
    double v_lo = across_u.v[0][v], v_hi = v_lo;
    for (int k = 1; k < across_u.n; ++k)
      v_lo = std::min(v_lo, across_u.v[k][v]), v_hi = std::max(v_hi, across_u.v[k][v]);
    const int iv0 = std::max(0, int(std::ceil(v_lo - e - 1))), iv1 = std::min(n - 1, int(std::floor(v_hi + e)));
    // The polygon's edges as r = r0 + (v - v0) * slope over [v_lo, v_hi] (edges along v: their two ends).
    struct Edge {
      double v_lo, v_hi, v0, r0, slope;
    };
    std::array<Edge, 16> edges;
    int edge_count = 0;
    for (int k = 0; k < across_u.n; ++k) {
      const glm::dvec3& p = across_u.v[k];
      const glm::dvec3& q = across_u.v[(k + 1) % across_u.n];
      const double dv = q[v] - p[v];
      edges[std::size_t(edge_count++)] =
          dv == 0 ? Edge{p[v], p[v], p[v], std::min(p[run], q[run]), 0}
                  : Edge{std::min(p[v], q[v]), std::max(p[v], q[v]), p[v], p[run], (q[run] - p[run]) / dv};
      if (dv == 0) edges[std::size_t(edge_count++)] = Edge{p[v], p[v], p[v], std::max(p[run], q[run]), 0};
    }
    for (int iv = iv0; iv <= iv1; ++iv) {
      // The run-range of the polygon's part in the slab lo <= v <= hi: the extremes of each edge's part in it
      // (a convex polygon's part in a slab is the hull of those).
      const double lo = iv - e, hi = iv + 1 + e;
      double r_lo = std::numeric_limits<double>::infinity(), r_hi = -r_lo;
      for (int k = 0; k < edge_count; ++k) {
        const Edge& g = edges[std::size_t(k)];
        const double a = std::max(lo, g.v_lo), b = std::min(hi, g.v_hi);
        if (a > b) continue;
        const double ra = g.r0 + (a - g.v0) * g.slope, rb = g.r0 + (b - g.v0) * g.slope;
        r_lo = std::min({r_lo, ra, rb}), r_hi = std::max({r_hi, ra, rb});
      }
      if (r_lo > r_hi) continue;
      const int ir0 = int(std::ceil(r_lo - e - 1)), ir1 = int(std::floor(r_hi + e));
      std::array<int, 3> cell{};
      cell[u] = iu;
      cell[v] = iv;
      if (occupancy.any_in_run(accessor, run, cell, ir0, ir1)) return true;
    }
  }
  return false;
}

namespace {

// ---- Part 3: winding numbers at every occupied cell centre ------------------------------------------------

// Positions in units of 2^-40 normalized: integers, exact for every float the proxy can hold at a level <= 16
// but the tiniest (|p| < 2^-17 rounds by at most 2^-41, far inside the clearance of part 2).
constexpr int kFixedBits = 40;
using Wide = __int128;

struct Fixed2 {
  std::int64_t x, y;
};

Wide orient(const Fixed2& a, const Fixed2& b, const Fixed2& p) {
  return Wide(b.x - a.x) * Wide(p.y - a.y) - Wide(b.y - a.y) * Wide(p.x - a.x);
}

// The top-left rule for a counter-clockwise triangle: a point on the edge a -> b counts as inside iff it would
// be strictly inside after the shift (+eps, -eps^2), the same shift for every triangle.
bool owns_edge(const Fixed2& a, const Fixed2& b) { return b.y < a.y || (b.y == a.y && b.x < a.x); }

// A triangle in the fixed units of part 3, counter-clockwise seen from +z, and what each covered column needs.
struct ColumnTriangle {
  Fixed2 v[3];
  double z[3];             // heights in cells
  std::int32_t sign;       // +1 where the triangle faces +z (a point below it is inside on its account)
  int cx0, cx1, cy0, cy1;  // the columns its bounding box spans (widened by one: rounding)
};

// Returns false for a triangle seen edge-on from z: under the top-left rule it covers no column centre.
bool column_triangle(const ProxyMesh& mesh, const std::array<std::uint32_t, 3>& t, std::uint32_t level,
                     ColumnTriangle& out) {
  const double fixed = std::ldexp(1.0, kFixedBits);
  for (int k = 0; k < 3; ++k) {
    const auto& p = mesh.positions[t[k]];
    out.v[k] = {std::llround(double(p[0]) * fixed), std::llround(double(p[1]) * fixed)};
    out.z[k] = (double(p[2]) + 1.0) * std::ldexp(1.0, int(level) - 1);
  }
  const Wide area = orient(out.v[0], out.v[1], out.v[2]);
  if (area == 0) return false;
  out.sign = area > 0 ? 1 : -1;
  if (area < 0) {
    std::swap(out.v[1], out.v[2]);
    std::swap(out.z[1], out.z[2]);
  }
  const int n = 1 << level;
  const double per_column = std::ldexp(1.0, int(level) - kFixedBits - 1), offset = std::ldexp(1.0, int(level) - 1);
  auto column_of = [&](std::int64_t f) { return double(f) * per_column + offset - 0.5; };
  out.cx0 = std::max(0, int(std::floor(column_of(std::min({out.v[0].x, out.v[1].x, out.v[2].x})))) - 1);
  out.cx1 = std::min(n - 1, int(std::ceil(column_of(std::max({out.v[0].x, out.v[1].x, out.v[2].x})))) + 1);
  out.cy0 = std::max(0, int(std::floor(column_of(std::min({out.v[0].y, out.v[1].y, out.v[2].y})))) - 1);
  out.cy1 = std::min(n - 1, int(std::ceil(column_of(std::max({out.v[0].y, out.v[1].y, out.v[2].y})))) + 1);
  return out.cx0 <= out.cx1 && out.cy0 <= out.cy1;
}

// Calls f(cx, cy, height) for every column centre in [cx0, cx1] x [cy0, cy1] the triangle covers (exact
// orientation tests, top-left rule).
template <class F>
void for_each_covered_column(const ColumnTriangle& t, std::uint32_t level, int cx0, int cx1, int cy0, int cy1,
                             const F& f) {
  const std::int64_t half = std::int64_t(1) << (kFixedBits - int(level)), one = std::int64_t(1) << kFixedBits;
  const Fixed2* from[3] = {&t.v[1], &t.v[2], &t.v[0]};  // edge k is opposite corner k
  const Fixed2* to[3] = {&t.v[2], &t.v[0], &t.v[1]};
  const double inverse_area = 1.0 / double(orient(t.v[0], t.v[1], t.v[2]));
  Wide dy[3];
  bool owns[3];
  for (int k = 0; k < 3; ++k) {
    dy[k] = Wide(to[k]->x - from[k]->x) * Wide(2 * half);
    owns[k] = owns_edge(*from[k], *to[k]);
  }
  const double dheight = (double(dy[0]) * t.z[0] + double(dy[1]) * t.z[1] + double(dy[2]) * t.z[2]) * inverse_area;
  for (int cx = cx0; cx <= cx1; ++cx) {
    const Fixed2 p0{(2 * std::int64_t(cx) + 1) * half - one, (2 * std::int64_t(cy0) + 1) * half - one};
    Wide e[3];
    for (int k = 0; k < 3; ++k) e[k] = orient(*from[k], *to[k], p0);
    // The plane's height, stepped in double: it only has to be right to well within half a cell.
    double height = (double(e[0]) * t.z[0] + double(e[1]) * t.z[1] + double(e[2]) * t.z[2]) * inverse_area;
    for (int cy = cy0; cy <= cy1; ++cy, e[0] += dy[0], e[1] += dy[1], e[2] += dy[2], height += dheight)
      if ((e[0] > 0 || (e[0] == 0 && owns[0])) && (e[1] > 0 || (e[1] == 0 && owns[1])) &&
          (e[2] > 0 || (e[2] == 0 && owns[2])))
        f(cx, cy, height);
  }
}

// The winding number at every occupied cell centre, column block by column block: the occupied leaves are
// grouped by the 8 x 8 columns they span, each triangle is binned to the blocks its bounding box meets, and each
// block's triangles are scan-converted over its 64 columns, adding their signs to the cells below each crossing
// in the block's leaves. Nothing per crossing is stored.
std::uint64_t cells_with_wrong_winding(const ProxyMesh& mesh, const LevelOccupancy& occupancy) {
  const std::uint32_t level = occupancy.level();
  using Leaf = openvdb::MaskGrid::TreeType::LeafNodeType;
  // Leaves by column block (x / 8, y / 8), then z.
  struct Stacked {
    std::uint64_t key;  // block << 32 | z + 2^31
    const Leaf* leaf;
  };
  std::vector<Stacked> stacked;
  stacked.reserve(occupancy.leaves().size());
  for (const Leaf* leaf : occupancy.leaves()) {
    const openvdb::Coord o = leaf->origin();
    const std::uint64_t block = std::uint64_t(o.y() >> 3) << 16 | std::uint64_t(o.x() >> 3);
    stacked.push_back({block << 32 | std::uint64_t(std::uint32_t(o.z()) ^ 0x80000000u), leaf});
  }
  std::sort(stacked.begin(), stacked.end(), [](const Stacked& a, const Stacked& b) { return a.key < b.key; });
  std::vector<std::uint64_t> blocks;  // distinct block keys
  std::vector<std::size_t> stack_begin;
  for (std::size_t i = 0; i < stacked.size(); ++i)
    if (i == 0 || (stacked[i].key >> 32) != (stacked[i - 1].key >> 32)) {
      blocks.push_back(stacked[i].key >> 32);
      stack_begin.push_back(i);
    }
  stack_begin.push_back(stacked.size());

  // Triangles binned to the blocks with leaves that their column range meets.
  std::vector<ColumnTriangle> triangles(mesh.triangles.size());
  std::vector<std::uint8_t> valid(mesh.triangles.size());
  tbb::parallel_for(std::size_t(0), mesh.triangles.size(),
                    [&](std::size_t i) { valid[i] = column_triangle(mesh, mesh.triangles[i], level, triangles[i]); });
  std::vector<std::uint64_t> bins;  // block index << 32 | triangle
  for (std::uint32_t i = 0; i < triangles.size(); ++i) {
    if (!valid[i]) continue;
    const ColumnTriangle& t = triangles[i];
    for (int by = t.cy0 >> 3; by <= t.cy1 >> 3; ++by)
      for (int bx = t.cx0 >> 3; bx <= t.cx1 >> 3; ++bx) {
        const std::uint64_t key = std::uint64_t(by) << 16 | std::uint64_t(bx);
        const auto found = std::lower_bound(blocks.begin(), blocks.end(), key);
        if (found != blocks.end() && *found == key) bins.push_back(std::uint64_t(found - blocks.begin()) << 32 | i);
      }
  }
  std::sort(bins.begin(), bins.end());

  std::atomic<std::uint64_t> wrong{0};
  std::vector<std::size_t> bin_begin(blocks.size() + 1, bins.size());
  for (std::size_t i = bins.size(); i-- > 0;) bin_begin[bins[i] >> 32] = i;
  for (std::size_t b = blocks.size(); b-- > 0;) bin_begin[b] = std::min(bin_begin[b], bin_begin[b + 1]);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks.size(), 16), [&](const auto& range) {
    std::uint64_t count = 0;
    // Per leaf of the stack: crossings above the whole leaf, per column (the leaf bit of (x, y, 0)); and those
    // above only some of its cells, per cell.
    std::vector<std::array<std::int16_t, 512>> winding, above_all;
    for (std::size_t b = range.begin(); b != range.end(); ++b) {
      const std::size_t s0 = stack_begin[b], s1 = stack_begin[b + 1];
      if (winding.size() < s1 - s0) winding.resize(s1 - s0), above_all.resize(s1 - s0);
      std::memset(winding.data(), 0, (s1 - s0) * sizeof winding[0]);
      std::memset(above_all.data(), 0, (s1 - s0) * sizeof above_all[0]);
      const int bx = int(blocks[b] & 0xFFFFu) << 3, by = int(blocks[b] >> 16) << 3;
      for (std::size_t i = bin_begin[b]; i < bin_begin[b + 1] && (bins[i] >> 32) == b; ++i) {
        const ColumnTriangle& t = triangles[std::uint32_t(bins[i])];
        for_each_covered_column(t, level, std::max(t.cx0, bx), std::min(t.cx1, bx + 7), std::max(t.cy0, by),
                                std::min(t.cy1, by + 7), [&](int cx, int cy, double height) {
                                  const int column = (cx & 7) << 6 | (cy & 7) << 3;  // leaf bit of (cx, cy, 0)
                                  for (std::size_t s = s0; s < s1; ++s) {
                                    const int z0 = stacked[s].leaf->origin().z();
                                    // Cells k whose centre z0 + k + 0.5 lies below the crossing.
                                    const double above = height - double(z0) - 0.5;
                                    if (above <= 0) continue;
                                    if (above > 7) {
                                      above_all[s - s0][std::size_t(column)] += std::int16_t(t.sign);
                                      continue;
                                    }
                                    auto& w = winding[s - s0];
                                    for (int k = 0, below = int(std::ceil(above)); k < below; ++k)
                                      w[std::size_t(column | k)] += std::int16_t(t.sign);
                                  }
                                });
      }
      for (std::size_t s = s0; s < s1; ++s) {
        const auto& mask = stacked[s].leaf->getValueMask();
        for (auto on = mask.beginOn(); on; ++on)
          if (winding[s - s0][on.pos()] + above_all[s - s0][on.pos() & ~7u] != 1) ++count;
      }
    }
    wrong += count;
  });
  return wrong;
}

}  // namespace

std::vector<glm::dvec3> to_cells(const ProxyMesh& mesh, std::uint32_t level) {
  std::vector<glm::dvec3> out(mesh.positions.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = to_cells(mesh.positions[i], level);
  return out;
}

bool is_closed_and_consistently_oriented(const ProxyMesh& mesh) {
  if (mesh.triangles.empty()) return false;
  std::vector<std::uint64_t> directed;
  directed.reserve(mesh.triangles.size() * 3);
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      if (t[k] == t[(k + 1) % 3]) return false;  // a degenerate edge
      directed.push_back(std::uint64_t(t[k]) << 32 | t[(k + 1) % 3]);
    }
  std::sort(directed.begin(), directed.end());
  if (std::adjacent_find(directed.begin(), directed.end()) != directed.end()) return false;  // an edge used twice
  for (const std::uint64_t e : directed)
    if (!std::binary_search(directed.begin(), directed.end(), e << 32 | e >> 32)) return false;  // a border edge
  return true;
}

std::vector<std::uint32_t> triangles_touching_cells(std::span<const glm::dvec3> cell_positions,
                                                    std::span<const std::array<std::uint32_t, 3>> mesh_triangles,
                                                    std::span<const std::uint32_t> triangles,
                                                    const LevelOccupancy& occupancy, double scale) {
  std::vector<std::uint8_t> touches(triangles.size(), 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, triangles.size(), 64), [&](const auto& range) {
    auto accessor = occupancy.accessor();
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      const auto& t = mesh_triangles[triangles[i]];
      touches[i] = triangle_touches_cells(cell_positions[t[0]] * scale, cell_positions[t[1]] * scale,
                                          cell_positions[t[2]] * scale, occupancy, accessor);
    }
  });
  std::vector<std::uint32_t> out;
  for (std::size_t i = 0; i < triangles.size(); ++i)
    if (touches[i]) out.push_back(triangles[i]);
  std::sort(out.begin(), out.end());
  return out;
}

EnclosureReport check_enclosure(const ProxyMesh& mesh, const LevelOccupancy& occupancy) {
  EnclosureReport report;
  report.closed = is_closed_and_consistently_oriented(mesh);
  const auto cells = to_cells(mesh, occupancy.level());
  std::vector<std::uint32_t> all(mesh.triangles.size());
  for (std::uint32_t i = 0; i < all.size(); ++i) all[i] = i;
  const auto touching = triangles_touching_cells(cells, mesh.triangles, all, occupancy);
  report.triangles_touching = touching.size();

  if (!report.closed || report.triangles_touching) return report;
  report.cells_checked = occupancy.cell_count();
  report.cells_outside = cells_with_wrong_winding(mesh, occupancy);
  return report;
}

}  // namespace vxp
