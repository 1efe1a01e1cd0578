#include "proxy_gap.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include "enclosure_check.h"

namespace vxp {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

std::vector<glm::dvec3> view_directions() {
  std::vector<glm::dvec3> out;
  for (int z = -1; z <= 1; ++z)
    for (int y = -1; y <= 1; ++y)
      for (int x = -1; x <= 1; ++x)
        if (x || y || z) out.push_back(glm::normalize(glm::dvec3(x, y, z)));
  return out;
}

GapStatistics statistics(std::vector<double> values) {
  GapStatistics out;
  out.count = values.size();
  if (values.empty()) return out;
  double sum = 0;
  for (double v : values) sum += v, out.max = std::max(out.max, v);
  out.mean = sum / double(values.size());
  auto quantile = [&](double q) {
    const std::size_t k = std::size_t(std::floor(q * double(values.size() - 1)));
    std::nth_element(values.begin(), values.begin() + std::ptrdiff_t(k), values.end());
    return values[k];
  };
  out.median = quantile(0.5);
  out.p95 = quantile(0.95);
  return out;
}

struct ViewResult {
  std::uint64_t rays = 0, entering = 0, hitting = 0, inside = 0;
  std::vector<double> front, back, miss;
};

ViewResult measure_view(const std::vector<glm::dvec3>& cells, const ProxyMesh& proxy, const LevelOccupancy& occupancy,
                        const glm::dvec3& d, std::uint32_t rays_per_axis) {
  ViewResult result;
  // An orthonormal frame (u, w, d).
  const glm::dvec3 helper = std::abs(d.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  const glm::dvec3 u = glm::normalize(glm::cross(helper, d)), w = glm::cross(d, u);
  double u0 = kInfinity, u1 = -kInfinity, w0 = kInfinity, w1 = -kInfinity;
  for (const auto& p : cells) {
    u0 = std::min(u0, glm::dot(p, u)), u1 = std::max(u1, glm::dot(p, u));
    w0 = std::min(w0, glm::dot(p, w)), w1 = std::max(w1, glm::dot(p, w));
  }
  const int N = int(rays_per_axis);
  const double h = std::max(u1 - u0, w1 - w0) / N;
  if (!(h > 0)) return result;
  // Ray (i, j) passes through u = u0 + (i + 0.5) h, w = w0 + (j + 0.5) h: grid coordinates x = (u - u0) / h - 0.5.
  std::vector<double> entry(std::size_t(N) * N, kInfinity), exit(std::size_t(N) * N, -kInfinity);
  for (const auto& t : proxy.triangles) {
    const glm::dvec3 &A = cells[t[0]], &B = cells[t[1]], &C = cells[t[2]];
    const double facing = glm::dot(glm::cross(B - A, C - A), d);
    if (facing == 0) continue;
    glm::dvec2 q[3];
    double depth[3];
    const glm::dvec3* corner[3] = {&A, &B, &C};
    for (int k = 0; k < 3; ++k) {
      q[k] = {(glm::dot(*corner[k], u) - u0) / h - 0.5, (glm::dot(*corner[k], w) - w0) / h - 0.5};
      depth[k] = glm::dot(*corner[k], d);
    }
    const double area = (q[1].x - q[0].x) * (q[2].y - q[0].y) - (q[1].y - q[0].y) * (q[2].x - q[0].x);
    if (area == 0) continue;
    const int i0 = std::max(0, int(std::ceil(std::min({q[0].x, q[1].x, q[2].x}))));
    const int i1 = std::min(N - 1, int(std::floor(std::max({q[0].x, q[1].x, q[2].x}))));
    for (int i = i0; i <= i1; ++i) {
      double y_lo = kInfinity, y_hi = -kInfinity;
      for (int k = 0; k < 3; ++k) {
        const glm::dvec2 &a = q[k], &b = q[(k + 1) % 3];
        if ((a.x <= i && i <= b.x) || (b.x <= i && i <= a.x)) {
          if (a.x == b.x) {
            y_lo = std::min({y_lo, a.y, b.y}), y_hi = std::max({y_hi, a.y, b.y});
          } else {
            const double y = a.y + (b.y - a.y) * (i - a.x) / (b.x - a.x);
            y_lo = std::min(y_lo, y), y_hi = std::max(y_hi, y);
          }
        }
      }
      const int j0 = std::max(0, int(std::ceil(y_lo))), j1 = std::min(N - 1, int(std::floor(y_hi)));
      for (int j = j0; j <= j1; ++j) {
        // Barycentric depth at (i, j).
        const double l1 = ((i - q[0].x) * (q[2].y - q[0].y) - (j - q[0].y) * (q[2].x - q[0].x)) / area;
        const double l2 = ((q[1].x - q[0].x) * (j - q[0].y) - (q[1].y - q[0].y) * (i - q[0].x)) / area;
        const double s = depth[0] + l1 * (depth[1] - depth[0]) + l2 * (depth[2] - depth[0]);
        const std::size_t r = std::size_t(j) * N + i;
        if (facing < 0)
          entry[r] = std::min(entry[r], s);
        else
          exit[r] = std::max(exit[r], s);
      }
    }
  }
  auto accessor = occupancy.accessor();
  result.rays = std::uint64_t(N) * N;
  for (int j = 0; j < N; ++j)
    for (int i = 0; i < N; ++i) {
      const std::size_t r = std::size_t(j) * N + i;
      if (entry[r] == kInfinity) continue;
      ++result.entering;
      const double s_in = entry[r], s_out = std::max(exit[r], s_in);
      const glm::dvec3 origin = (u0 + (i + 0.5) * h) * u + (w0 + (j + 0.5) * h) * w;
      const double hit = occupancy.first_occupied(accessor, origin, d, s_in, s_out);
      if (std::isnan(hit)) {
        result.miss.push_back(s_out - s_in);
        continue;
      }
      ++result.hitting;
      if (hit <= s_in) ++result.inside;
      result.front.push_back(hit - s_in);
      const double last = occupancy.first_occupied(accessor, origin + d * s_out, -d, 0, s_out - s_in);
      result.back.push_back(std::isnan(last) ? 0 : last);
    }
  return result;
}

nlohmann::json statistics_json(const GapStatistics& s) {
  return {{"rays", s.count}, {"mean", s.mean}, {"median", s.median}, {"p95", s.p95}, {"max", s.max}};
}

}  // namespace

ProxyGap measure_proxy_gap(const ProxyMesh& proxy, const LevelOccupancy& occupancy, const GapOptions& options) {
  const auto cells = to_cells(proxy, occupancy.level());
  std::vector<glm::dvec3> directions = options.directions.empty() ? view_directions() : options.directions;
  for (auto& d : directions) d = glm::normalize(d);
  std::vector<ViewResult> views(directions.size());
  tbb::parallel_for(std::size_t(0), directions.size(), [&](std::size_t v) {
    views[v] = measure_view(cells, proxy, occupancy, directions[v], options.rays_per_axis);
  });
  ProxyGap gap;
  gap.level = occupancy.level();
  std::vector<double> front, back, miss;
  for (const auto& v : views) {
    gap.rays += v.rays;
    gap.rays_entering += v.entering;
    gap.rays_hitting += v.hitting;
    gap.entries_inside_voxels += v.inside;
    front.insert(front.end(), v.front.begin(), v.front.end());
    back.insert(back.end(), v.back.begin(), v.back.end());
    miss.insert(miss.end(), v.miss.begin(), v.miss.end());
  }
  gap.front = statistics(std::move(front));
  gap.back = statistics(std::move(back));
  gap.miss = statistics(std::move(miss));
  return gap;
}

nlohmann::json gap_json(const ProxyGap& gap) {
  return {{"level", gap.level},
          {"rays", gap.rays},
          {"rays_entering", gap.rays_entering},
          {"rays_hitting", gap.rays_hitting},
          {"entries_inside_voxels", gap.entries_inside_voxels},
          {"front_cells", statistics_json(gap.front)},
          {"back_cells", statistics_json(gap.back)},
          {"miss_cells", statistics_json(gap.miss)}};
}

}  // namespace vxp
