#include "analytic_meshes.h"

#include <cmath>
#include <map>

#include <glm/geometric.hpp>

namespace vxp::test {
namespace {

void add_triangle(TriangleSoup& soup, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
  soup.corners.push_back({a.x, a.y, a.z});
  soup.corners.push_back({b.x, b.y, b.z});
  soup.corners.push_back({c.x, c.y, c.z});
  soup.material.push_back(0);
}

TriangleSoup empty_soup() {
  TriangleSoup soup;
  soup.materials.push_back(Material{"test", {0.5f, 0.5f, 0.5f}, -1});
  return soup;
}

}  // namespace

TriangleSoup icosphere(const glm::dvec3& centre, double radius, int subdivisions) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<glm::dvec3> v = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                               {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  for (auto& p : v) p = glm::normalize(p);
  std::vector<std::array<int, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                       {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                       {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                       {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> midpoint;
    auto mid = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto found = midpoint.find(key);
      if (found != midpoint.end()) return found->second;
      v.push_back(glm::normalize(v[a] + v[b]));
      return midpoint[key] = static_cast<int>(v.size()) - 1;
    };
    std::vector<std::array<int, 3>> next;
    for (const auto& tri : f) {
      const int a = mid(tri[0], tri[1]), b = mid(tri[1], tri[2]), c = mid(tri[2], tri[0]);
      next.push_back({tri[0], a, c});
      next.push_back({tri[1], b, a});
      next.push_back({tri[2], c, b});
      next.push_back({a, b, c});
    }
    f = std::move(next);
  }
  TriangleSoup soup = empty_soup();
  for (const auto& tri : f)
    add_triangle(soup, centre + radius * v[tri[0]], centre + radius * v[tri[1]], centre + radius * v[tri[2]]);
  return soup;
}

TriangleSoup torus(double major, double minor, int major_segments, int minor_segments) {
  auto point = [&](int i, int j) {
    const double u = 2 * M_PI * i / major_segments, w = 2 * M_PI * j / minor_segments;
    return glm::dvec3((major + minor * std::cos(w)) * std::cos(u), (major + minor * std::cos(w)) * std::sin(u),
                      minor * std::sin(w));
  };
  TriangleSoup soup = empty_soup();
  for (int i = 0; i < major_segments; ++i)
    for (int j = 0; j < minor_segments; ++j) {
      const glm::dvec3 a = point(i, j), b = point(i + 1, j), c = point(i + 1, j + 1), d = point(i, j + 1);
      add_triangle(soup, a, b, c);
      add_triangle(soup, a, c, d);
    }
  return soup;
}

TriangleSoup box(const glm::dvec3& lo, const glm::dvec3& hi, const glm::dmat3& rotation) {
  auto corner = [&](int i) {
    return rotation * glm::dvec3(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z);
  };
  // Quads as corner indices, outward counter-clockwise.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  TriangleSoup soup = empty_soup();
  for (const auto& q : quads) {
    add_triangle(soup, corner(q[0]), corner(q[1]), corner(q[2]));
    add_triangle(soup, corner(q[0]), corner(q[2]), corner(q[3]));
  }
  return soup;
}

glm::dmat3 rotation_xyz(double ax, double ay, double az) {
  const glm::dmat3 rx(1, 0, 0, 0, std::cos(ax), std::sin(ax), 0, -std::sin(ax), std::cos(ax));
  const glm::dmat3 ry(std::cos(ay), 0, -std::sin(ay), 0, 1, 0, std::sin(ay), 0, std::cos(ay));
  const glm::dmat3 rz(std::cos(az), std::sin(az), 0, -std::sin(az), std::cos(az), 0, 0, 0, 1);
  return rz * ry * rx;
}

TriangleSoup transformed(TriangleSoup soup, double scale, const glm::dvec3& offset) {
  for (auto& c : soup.corners)
    for (int a = 0; a < 3; ++a) c[a] = scale * c[a] + offset[a];
  return soup;
}

VoxelSet voxel_set(const VoxelGridSet& grids) {
  VoxelSet set;
  for (auto it = grids.surface->cbeginValueOn(); it; ++it) {
    const openvdb::Coord c = it.getCoord();
    set.emplace(c.x(), c.y(), c.z());
  }
  return set;
}

std::vector<glm::dvec3> sample_surface(const TriangleSoup& soup, std::size_t count, std::uint64_t seed) {
  std::vector<double> areas(soup.triangle_count());
  for (std::size_t t = 0; t < areas.size(); ++t) {
    const auto& a = soup.corners[3 * t];
    const auto& b = soup.corners[3 * t + 1];
    const auto& c = soup.corners[3 * t + 2];
    const glm::dvec3 pa(a[0], a[1], a[2]), pb(b[0], b[1], b[2]), pc(c[0], c[1], c[2]);
    areas[t] = 0.5 * glm::length(glm::cross(pb - pa, pc - pa));
  }
  std::mt19937_64 rng(seed);
  std::discrete_distribution<std::size_t> pick(areas.begin(), areas.end());
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<glm::dvec3> points;
  points.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    const std::size_t t = pick(rng);
    const double r1 = std::sqrt(unit(rng)), r2 = unit(rng);
    const auto& a = soup.corners[3 * t];
    const auto& b = soup.corners[3 * t + 1];
    const auto& c = soup.corners[3 * t + 2];
    const glm::dvec3 pa(a[0], a[1], a[2]), pb(b[0], b[1], b[2]), pc(c[0], c[1], c[2]);
    points.push_back((1 - r1) * pa + r1 * (1 - r2) * pb + r1 * r2 * pc);
  }
  return points;
}

std::array<int, 3> voxel_of(const GridTransform& grid, const glm::dvec3& p) {
  std::array<int, 3> v;
  for (int a = 0; a < 3; ++a) v[a] = static_cast<int>(std::floor((p[a] - grid.origin[a]) / grid.voxel_size));
  return v;
}

}  // namespace vxp::test
