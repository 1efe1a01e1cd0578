#include "enclosing_decimation.h"

// The mesh first: QuadricT.hh uses OpenMesh's vector traits without including them.
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <OpenMesh/Core/Geometry/QuadricT.hh>

#include <algorithm>
#include <cmath>
#include <queue>

#include <glm/geometric.hpp>

#include "enclosure_check.h"

namespace vxp {

namespace {

using Mesh = OpenMesh::TriMesh_ArrayKernelT<>;
using Quadric = OpenMesh::Geometry::Quadricd;

double determinant(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
  return glm::dot(a, glm::cross(b, c));
}

// True if some occupied cell lies wholly inside tetrahedron (p, q, a, b): only possible where the tetrahedron is
// at least a cell thick across each face; then every occupied cell of its bounding box has its centre tested.
bool holds_a_cell(const glm::dvec3& p, const glm::dvec3& q, const glm::dvec3& a, const glm::dvec3& b,
                  const LevelOccupancy& occupancy, LevelOccupancy::Accessor& accessor) {
  const double six_volume = std::abs(determinant(q - p, a - p, b - p));
  const double faces[4] = {glm::length(glm::cross(q - p, a - p)), glm::length(glm::cross(q - p, b - p)),
                           glm::length(glm::cross(a - p, b - p)), glm::length(glm::cross(a - q, b - q))};
  for (double f : faces)
    if (six_volume < f) return false;  // height 3 V / (f / 2) = six_volume / f below a cell
  const glm::dvec3 lo = glm::min(glm::min(p, q), glm::min(a, b)), hi = glm::max(glm::max(p, q), glm::max(a, b));
  const int n = static_cast<int>(occupancy.cells_per_axis());
  const double sign = determinant(q - p, a - p, b - p) > 0 ? 1.0 : -1.0;
  auto same_side = [&](const glm::dvec3& x, const glm::dvec3& y, const glm::dvec3& z, const glm::dvec3& w,
                       const glm::dvec3& c) {
    // c on the same side of plane (x, y, z) as w.
    return determinant(y - x, z - x, c - x) * determinant(y - x, z - x, w - x) > 0;
  };
  (void)sign;
  for (int z = std::max(0, int(std::floor(lo.z))); z <= std::min(n - 1, int(std::floor(hi.z))); ++z)
    for (int y = std::max(0, int(std::floor(lo.y))); y <= std::min(n - 1, int(std::floor(hi.y))); ++y)
      for (int x = std::max(0, int(std::floor(lo.x))); x <= std::min(n - 1, int(std::floor(hi.x))); ++x) {
        if (!LevelOccupancy::occupied(accessor, x, y, z)) continue;
        const glm::dvec3 c(x + 0.5, y + 0.5, z + 0.5);
        if (same_side(p, q, a, b, c) && same_side(p, q, b, a, c) && same_side(p, a, b, q, c) &&
            same_side(q, a, b, p, c))
          return true;
      }
  return false;
}

struct Candidate {
  double cost;
  int halfedge;
  std::uint32_t from_stamp, to_stamp;
  // The queue pops the smallest cost; ties by halfedge index, so the order depends only on the mesh.
  bool operator<(const Candidate& o) const { return cost != o.cost ? cost > o.cost : halfedge > o.halfedge; }
};

class Decimator {
 public:
  Decimator(const ProxyMesh& input, const LevelOccupancy& occupancy)
      : occupancy_(occupancy), accessor_(occupancy.accessor()), cells_(to_cells(input, occupancy.level())) {
    mesh_.request_vertex_status();
    mesh_.request_edge_status();
    mesh_.request_halfedge_status();
    mesh_.request_face_status();
    std::vector<Mesh::VertexHandle> v;
    v.reserve(input.positions.size());
    for (const auto& p : input.positions) v.push_back(mesh_.add_vertex(Mesh::Point(p[0], p[1], p[2])));
    for (const auto& t : input.triangles) mesh_.add_face(v[t[0]], v[t[1]], v[t[2]]);
    quadrics_.assign(mesh_.n_vertices(), Quadric());
    stamps_.assign(mesh_.n_vertices(), 0);
    // Quadrics in cells, so that costs read as squared distances in cells.
    for (auto f : mesh_.faces()) {
      glm::dvec3 c[3];
      int k = 0;
      for (auto vh : mesh_.fv_range(f)) c[k++] = cells_[vh.idx()];
      glm::dvec3 n = glm::cross(c[1] - c[0], c[2] - c[0]);
      const double length = glm::length(n);
      if (length == 0) continue;
      n /= length;
      const Quadric plane(n.x, n.y, n.z, -glm::dot(n, c[0]));
      for (auto vh : mesh_.fv_range(f)) quadrics_[vh.idx()] += plane;
    }
    for (auto h : mesh_.halfedges()) push(h);
  }

  void run(std::uint32_t target, DecimationReport& report) {
    std::size_t faces = mesh_.n_faces();
    report.triangles_before = faces;
    while (faces > target && !queue_.empty()) {
      const Candidate c = queue_.top();
      queue_.pop();
      const auto h = mesh_.halfedge_handle(c.halfedge);
      if (mesh_.status(h).deleted()) continue;
      const auto p = mesh_.from_vertex_handle(h), q = mesh_.to_vertex_handle(h);
      if (stamps_[p.idx()] != c.from_stamp || stamps_[q.idx()] != c.to_stamp) continue;  // stale
      if (!mesh_.is_collapse_ok(h)) continue;
      if (folds(p, q)) {
        ++report.refused_fold;
        continue;
      }
      if (sweep_touches(p, q)) {
        ++report.refused_enclosure;
        continue;
      }
      // The triangles on edge (p, q) go away with it.
      faces -= mesh_.is_boundary(mesh_.edge_handle(h)) ? 1 : 2;
      quadrics_[q.idx()] += quadrics_[p.idx()];
      mesh_.collapse(h);
      ++report.collapses;
      // Every candidate around q, and around its neighbours, may score or fare differently now.
      ++stamps_[q.idx()];
      for (auto n : mesh_.vv_range(q)) ++stamps_[n.idx()];
      for (auto n : mesh_.vv_range(q))
        for (auto out : mesh_.voh_range(n)) push(out), push(mesh_.opposite_halfedge_handle(out));
    }
    report.triangles = faces;
    report.target_met = faces <= target;
  }

  ProxyMesh result() {
    mesh_.garbage_collection();
    ProxyMesh out;
    out.positions.reserve(mesh_.n_vertices());
    for (auto vh : mesh_.vertices()) {
      const auto p = mesh_.point(vh);
      out.positions.push_back({p[0], p[1], p[2]});
    }
    for (auto f : mesh_.faces()) {
      std::array<std::uint32_t, 3> t{};
      int k = 0;
      for (auto vh : mesh_.fv_range(f)) t[k++] = static_cast<std::uint32_t>(vh.idx());
      out.triangles.push_back(t);
    }
    return out;
  }

 private:
  void push(Mesh::HalfedgeHandle h) {
    const auto p = mesh_.from_vertex_handle(h), q = mesh_.to_vertex_handle(h);
    Quadric sum = quadrics_[p.idx()];
    sum += quadrics_[q.idx()];
    const glm::dvec3& at = cells_[q.idx()];
    const double cost = std::max(0.0, sum(OpenMesh::Vec3d(at.x, at.y, at.z)));
    queue_.push({cost, h.idx(), stamps_[p.idx()], stamps_[q.idx()]});
  }

  // The corners of each triangle around p that does not hold q: (a, b) counter-clockwise after p.
  template <class F>
  void for_each_moving_triangle(Mesh::VertexHandle p, Mesh::VertexHandle q, const F& f) {
    for (auto fh : mesh_.vf_range(p)) {
      Mesh::VertexHandle corner[3];
      int k = 0, at = 0;
      for (auto vh : mesh_.fv_range(fh)) {
        if (vh == p) at = k;
        corner[k++] = vh;
      }
      const auto a = corner[(at + 1) % 3], b = corner[(at + 2) % 3];
      if (a == q || b == q) continue;
      f(a, b);
    }
  }

  bool folds(Mesh::VertexHandle p, Mesh::VertexHandle q) {
    bool fold = false;
    const glm::dvec3 &P = cells_[p.idx()], &Q = cells_[q.idx()];
    for_each_moving_triangle(p, q, [&](Mesh::VertexHandle a, Mesh::VertexHandle b) {
      const glm::dvec3 &A = cells_[a.idx()], &B = cells_[b.idx()];
      const glm::dvec3 before = glm::cross(A - P, B - P), after = glm::cross(A - Q, B - Q);
      if (glm::dot(before, after) <= 0) fold = true;
    });
    return fold;
  }

  bool sweep_touches(Mesh::VertexHandle p, Mesh::VertexHandle q) {
    const glm::dvec3 &P = cells_[p.idx()], &Q = cells_[q.idx()];
    bool touches = false;
    for_each_moving_triangle(p, q, [&](Mesh::VertexHandle a, Mesh::VertexHandle b) {
      if (touches) return;
      const glm::dvec3 &A = cells_[a.idx()], &B = cells_[b.idx()];
      // The tetrahedron's faces other than (p, a, b), which is the surface as it is and known to be clear; the
      // face (p, q, b) is the next triangle's (p, q, a), but a ring can be open at q's triangles, so test both.
      touches = triangle_touches_cells(Q, A, B, occupancy_, accessor_) ||
                triangle_touches_cells(P, Q, A, occupancy_, accessor_) ||
                triangle_touches_cells(P, Q, B, occupancy_, accessor_) ||
                holds_a_cell(P, Q, A, B, occupancy_, accessor_);
    });
    return touches;
  }

  const LevelOccupancy& occupancy_;
  LevelOccupancy::Accessor accessor_;
  Mesh mesh_;
  std::vector<glm::dvec3> cells_;
  std::vector<Quadric> quadrics_;
  std::vector<std::uint32_t> stamps_;
  std::priority_queue<Candidate> queue_;
};

}  // namespace

ProxyMesh decimate_enclosing(const ProxyMesh& mesh, const LevelOccupancy& occupancy, std::uint32_t target_triangles,
                             DecimationReport* report) {
  DecimationReport local;
  Decimator decimator(mesh, occupancy);
  decimator.run(target_triangles, report ? *report : local);
  return decimator.result();
}

}  // namespace vxp
