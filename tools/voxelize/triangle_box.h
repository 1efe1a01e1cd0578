// Exact-in-double triangle / axis-aligned box geometry for the voxelizer: the separating axis overlap test
// (Akenine-Moeller 2001, closed boxes, valid for degenerate triangles too) and Sutherland-Hodgman clipping of
// a triangle to a box (the part of the triangle inside a voxel, for area weights and a representative point).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace vxp::voxelize_detail {

// The 13 separating axes of a triangle and an axis-aligned box, less the 3 box axes (which a caller covers by
// only testing boxes inside the triangle's bounding box): the triangle normal and the 9 edge x axis products.
// For each axis a: the interval [lo, hi] of the triangle's projection and the box radius factor |ax|+|ay|+|az|.
struct TriangleAxes {
  std::array<glm::dvec3, 10> axis;
  std::array<double, 10> lo, hi, extent;

  explicit TriangleAxes(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
    const glm::dvec3 e[3] = {b - a, c - b, a - c};
    axis[0] = glm::cross(e[0], e[1]);
    int n = 1;
    for (int i = 0; i < 3; ++i)      // box axis i
      for (int j = 0; j < 3; ++j) {  // triangle edge j: unit_i x e_j
        glm::dvec3 u(0.0);
        u[i] = 1.0;
        axis[n++] = glm::cross(u, e[j]);
      }
    for (int k = 0; k < 10; ++k) {
      const double pa = glm::dot(axis[k], a), pb = glm::dot(axis[k], b), pc = glm::dot(axis[k], c);
      lo[k] = std::min({pa, pb, pc});
      hi[k] = std::max({pa, pb, pc});
      extent[k] = std::abs(axis[k].x) + std::abs(axis[k].y) + std::abs(axis[k].z);
    }
  }

  // True if the triangle meets the closed box centred at `centre` with half-size `half` on every axis,
  // given that the box lies within the triangle's closed bounding box range (box axes not tested here).
  bool overlaps(const glm::dvec3& centre, double half) const {
    for (int k = 0; k < 10; ++k) {
      const double p = glm::dot(axis[k], centre);
      const double r = half * extent[k];
      if (p - r > hi[k] || p + r < lo[k]) return false;
    }
    return true;
  }
};

// A convex polygon of at most 9 vertices (a triangle clipped by 6 planes).
struct Polygon {
  std::array<glm::dvec3, 12> v;
  int n = 0;
};

// Clips triangle (a, b, c) to the closed unit box [0, 1]^3 (the caller passes coordinates relative to the
// cell's minimum corner, so the numbers stay small). Planes the polygon lies wholly inside are skipped.
inline Polygon clip_to_unit_box(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
  Polygon buffers[2];
  buffers[0].v[0] = a;
  buffers[0].v[1] = b;
  buffers[0].v[2] = c;
  buffers[0].n = 3;
  int current = 0;
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      const Polygon& poly = buffers[current];
      // Inside: x >= 0 (side 0) or x <= 1 (side 1), as a signed distance d >= 0.
      double d[12];
      bool all_inside = true;
      for (int i = 0; i < poly.n; ++i) {
        d[i] = side == 0 ? poly.v[i][axis] : 1.0 - poly.v[i][axis];
        all_inside &= d[i] >= 0;
      }
      if (all_inside) continue;
      Polygon& next = buffers[1 - current];
      next.n = 0;
      for (int i = 0; i < poly.n; ++i) {
        const int j = i + 1 == poly.n ? 0 : i + 1;
        if (d[i] >= 0) next.v[next.n++] = poly.v[i];
        if ((d[i] >= 0) != (d[j] >= 0)) {
          const double t = d[i] / (d[i] - d[j]);
          glm::dvec3 x = poly.v[i] + t * (poly.v[j] - poly.v[i]);
          x[axis] = side == 0 ? 0.0 : 1.0;  // exactly on the plane
          next.v[next.n++] = x;
        }
      }
      current = 1 - current;
      if (next.n == 0) return next;
    }
  }
  return buffers[current];
}

// Area and centroid of a planar convex polygon whose plane has unit normal `normal` (one square root).
inline void area_and_centroid(const Polygon& poly, const glm::dvec3& normal, double& area, glm::dvec3& centroid) {
  area = 0;
  centroid = poly.n > 0 ? poly.v[0] : glm::dvec3(0.0);
  if (poly.n < 3) return;
  glm::dvec3 weighted(0.0);
  double twice_area = 0;
  for (int i = 1; i + 1 < poly.n; ++i) {
    // Signed doubled area of the fan triangle along the plane normal (all of one sign for a convex polygon).
    const double w = std::abs(glm::dot(glm::cross(poly.v[i] - poly.v[0], poly.v[i + 1] - poly.v[0]), normal));
    twice_area += w;
    weighted += w * (poly.v[0] + poly.v[i] + poly.v[i + 1]);
  }
  area = 0.5 * twice_area;
  if (twice_area > 0) {
    centroid = weighted / (3.0 * twice_area);
  } else {
    glm::dvec3 sum(0.0);
    for (int i = 0; i < poly.n; ++i) sum += poly.v[i];
    centroid = sum / static_cast<double>(poly.n);
  }
}

}  // namespace vxp::voxelize_detail
