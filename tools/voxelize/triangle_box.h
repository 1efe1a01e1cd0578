// Exact-in-double triangle / axis-aligned box geometry for the voxelizer: the separating axis overlap test
// (Akenine-Moeller 2001, closed boxes, valid for degenerate triangles too) and Sutherland-Hodgman clipping of
// a triangle to a box (the part of the triangle inside a voxel, for area weights and a representative point).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include <glm/vec3.hpp>
#include <glm/geometric.hpp>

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

// Clips triangle (a, b, c) to the closed box [lo, lo + 1]^3 (coordinates relative to anything; the caller
// passes them relative to the box corner so that the numbers stay small).
inline Polygon clip_to_unit_box(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
  Polygon poly;
  poly.v[0] = a;
  poly.v[1] = b;
  poly.v[2] = c;
  poly.n = 3;
  Polygon next;
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      // Inside: x >= 0 (side 0) or x <= 1 (side 1), as a signed distance d >= 0.
      auto distance = [&](const glm::dvec3& p) { return side == 0 ? p[axis] : 1.0 - p[axis]; };
      bool all_inside = true;
      for (int i = 0; i < poly.n; ++i) all_inside &= distance(poly.v[i]) >= 0;
      if (all_inside) continue;
      next.n = 0;
      for (int i = 0; i < poly.n; ++i) {
        const glm::dvec3& p = poly.v[i];
        const glm::dvec3& q = poly.v[(i + 1) % poly.n];
        const double dp = distance(p), dq = distance(q);
        if (dp >= 0) next.v[next.n++] = p;
        if ((dp >= 0) != (dq >= 0)) {
          const double t = dp / (dp - dq);
          glm::dvec3 x = p + t * (q - p);
          x[axis] = side == 0 ? 0.0 : 1.0;  // exactly on the plane
          next.v[next.n++] = x;
        }
      }
      poly = next;
      if (poly.n == 0) return poly;
    }
  }
  return poly;
}

// Area and centroid of a planar convex polygon.
inline void area_and_centroid(const Polygon& poly, double& area, glm::dvec3& centroid) {
  area = 0;
  centroid = poly.n > 0 ? poly.v[0] : glm::dvec3(0.0);
  if (poly.n < 3) return;
  glm::dvec3 weighted(0.0);
  for (int i = 1; i + 1 < poly.n; ++i) {
    const double a = 0.5 * glm::length(glm::cross(poly.v[i] - poly.v[0], poly.v[i + 1] - poly.v[0]));
    area += a;
    weighted += a * (poly.v[0] + poly.v[i] + poly.v[i + 1]) / 3.0;
  }
  if (area > 0) {
    centroid = weighted / area;
  } else {
    glm::dvec3 sum(0.0);
    for (int i = 0; i < poly.n; ++i) sum += poly.v[i];
    centroid = sum / static_cast<double>(poly.n);
  }
}

}  // namespace vxp::voxelize_detail
