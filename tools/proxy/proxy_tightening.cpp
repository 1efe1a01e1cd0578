#include "proxy_tightening.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <map>

#include <glm/geometric.hpp>

#include "enclosure_check.h"

namespace vxp {

namespace {

using Triangle = std::array<std::uint32_t, 3>;

std::vector<glm::dvec3> vertex_normals(const std::vector<glm::dvec3>& cells, const std::vector<Triangle>& triangles) {
  std::vector<glm::dvec3> normals(cells.size(), glm::dvec3(0));
  for (const auto& t : triangles) {
    const glm::dvec3 n = glm::cross(cells[t[1]] - cells[t[0]], cells[t[2]] - cells[t[0]]);  // area-weighted
    for (int k = 0; k < 3; ++k) normals[t[k]] += n;
  }
  for (auto& n : normals) {
    const double length = glm::length(n);
    n = length > 0 ? n / length : glm::dvec3(0);
  }
  return normals;
}

// Where a point should move: `clearance` before the first occupied cell along -normal, at most `max_move` in.
struct Accessors {
  LevelOccupancy::Accessor cells, interior;
};

// Sets `target` and returns true where a voxel lies within reach behind `p`; else leaves it.
bool target_of(const glm::dvec3& p, const glm::dvec3& normal, const LevelOccupancy& occupancy, Accessors& accessors,
               const TightenOptions& options, double clearance, glm::dvec3& target) {
  if (normal == glm::dvec3(0)) return false;
  const double reach = options.max_move + clearance;
  double hit = occupancy.first_occupied(accessors.cells, p, -normal, 0, reach);
  if (options.interior) {
    const double scale = std::ldexp(1.0, int(options.interior->level()) - int(occupancy.level()));
    const double inside = options.interior->first_occupied(accessors.interior, p * scale, -normal, 0, reach * scale);
    if (!std::isnan(inside) && !(inside / scale >= hit)) hit = inside / scale;
  }
  if (std::isnan(hit)) return false;
  target = p - normal * std::clamp(hit - clearance, 0.0, options.max_move);
  return true;
}

// The nearest position a float proxy vertex can take (normalized coordinates are what the package stores, and
// what the enclosure is checked on). Below 2^-29 a float has bits under 2^-52, which p + 1 would round off
// (enclosure_check.h's to_cells), so there it is rounded to a multiple of 2^-52: then p -> cells -> p is exact.
glm::dvec3 representable(const glm::dvec3& cell, double to_normalized, double to_cells) {
  glm::dvec3 out;
  for (int a = 0; a < 3; ++a) {
    const float p =
        float(std::ldexp(std::nearbyint(std::ldexp(double(float(cell[a] * to_normalized - 1.0)), 52)), -52));
    out[a] = (double(p) + 1.0) * to_cells;
  }
  return out;
}

std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) {
  return a < b ? std::uint64_t(a) << 32 | b : std::uint64_t(b) << 32 | a;
}

// Splits the marked edges (key -> new vertex index) red-green: a triangle with k split edges becomes k + 1.
std::vector<Triangle> split_triangles(const std::vector<Triangle>& triangles,
                                      const std::map<std::uint64_t, std::uint32_t>& midpoints,
                                      const std::vector<glm::dvec3>& cells) {
  std::vector<Triangle> out;
  out.reserve(triangles.size() * 2);
  auto midpoint = [&](std::uint32_t a, std::uint32_t b) -> std::int64_t {
    const auto it = midpoints.find(edge_key(a, b));
    return it == midpoints.end() ? -1 : std::int64_t(it->second);
  };
  for (const auto& t : triangles) {
    std::int64_t m[3];
    int marked = 0;
    for (int k = 0; k < 3; ++k) marked += (m[k] = midpoint(t[k], t[(k + 1) % 3])) >= 0;
    if (marked == 0) {
      out.push_back(t);
      continue;
    }
    // Rotate so that edge 0 (v0 v1) is split and, with two split edges, edge 1 (v1 v2) is the other one.
    int r = 0;
    if (marked == 1)
      while (m[r] < 0) ++r;
    else if (marked == 2)
      while (!(m[r] >= 0 && m[(r + 1) % 3] >= 0)) ++r;
    const std::uint32_t v0 = t[r], v1 = t[(r + 1) % 3], v2 = t[(r + 2) % 3];
    const auto m0 = std::uint32_t(m[r]), m1 = std::uint32_t(m[(r + 1) % 3]), m2 = std::uint32_t(m[(r + 2) % 3]);
    if (marked == 1) {
      out.push_back({v0, m0, v2});
      out.push_back({m0, v1, v2});
    } else if (marked == 2) {
      out.push_back({m0, v1, m1});
      // The quad v0 m0 m1 v2, cut along its shorter diagonal.
      if (glm::distance(cells[v0], cells[m1]) <= glm::distance(cells[m0], cells[v2])) {
        out.push_back({v0, m0, m1});
        out.push_back({v0, m1, v2});
      } else {
        out.push_back({v0, m0, v2});
        out.push_back({m0, m1, v2});
      }
    } else {
      out.push_back({v0, m0, m2});
      out.push_back({m0, v1, m1});
      out.push_back({m2, m1, v2});
      out.push_back({m0, m1, m2});
    }
  }
  return out;
}

struct Edge {
  std::uint32_t a, b;
};

std::vector<Edge> edges_of(const std::vector<Triangle>& triangles) {
  std::vector<std::uint64_t> keys;
  keys.reserve(triangles.size() * 3);
  for (const auto& t : triangles)
    for (int k = 0; k < 3; ++k) keys.push_back(edge_key(t[k], t[(k + 1) % 3]));
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  std::vector<Edge> out(keys.size());
  for (std::size_t i = 0; i < keys.size(); ++i) out[i] = {std::uint32_t(keys[i] >> 32), std::uint32_t(keys[i])};
  return out;
}

}  // namespace

ProxyMesh tighten_proxy(const ProxyMesh& coarser, const LevelOccupancy& occupancy, const TightenOptions& options,
                        TightenReport* report) {
  TightenReport local;
  TightenReport& r = report ? *report : local;
  r.triangles_before = coarser.triangles.size();
  std::vector<glm::dvec3> cells = to_cells(coarser, occupancy.level());
  std::vector<Triangle> triangles = coarser.triangles;
  std::vector<glm::dvec3> start_of_all = cells;  // where each vertex was before the first round
  const double to_normalized = std::ldexp(1.0, 1 - int(occupancy.level()));
  const double to_cells = std::ldexp(1.0, int(occupancy.level()) - 1);
  auto stored = [&](const glm::dvec3& c) { return representable(c, to_normalized, to_cells); };
  for (auto& c : cells) c = stored(c);
  start_of_all = cells;

  for (std::uint32_t round = 0; round < options.rounds; ++round) {
    const auto normals = vertex_normals(cells, triangles);
    // Where the surface bends outwards between two vertices (the normals part along the edge), the chord between
    // them sags inside it by about |ab| theta / 8 (theta the angle between the normals): the ends keep that much
    // more clearance, so that the chord clears the voxels instead of being pulled back in step 3.
    std::vector<double> clearance(cells.size(), options.clearance);
    for (const auto [a, b] : edges_of(triangles)) {
      const glm::dvec3 ab = cells[b] - cells[a];
      if (glm::dot(normals[b] - normals[a], ab) <= 0) continue;  // bends inwards: the chord lies outside
      const double theta = std::acos(std::clamp(glm::dot(normals[a], normals[b]), -1.0, 1.0));
      const double sag = glm::length(ab) * theta / 8;
      clearance[a] = std::max(clearance[a], options.clearance + sag);
      clearance[b] = std::max(clearance[b], options.clearance + sag);
    }
    std::vector<glm::dvec3> targets = cells, raw;
    std::vector<std::uint8_t> guided(cells.size(), 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells.size(), 256), [&](const auto& range) {
      Accessors accessor{occupancy.accessor(), (options.interior ? *options.interior : occupancy).accessor()};
      for (std::size_t v = range.begin(); v != range.end(); ++v)
        guided[v] = target_of(cells[v], normals[v], occupancy, accessor, options, clearance[v], targets[v]);
    });
    // A vertex with no voxel within reach behind it (its normal points into open space: a concavity the proxy
    // spans, or a fold facing out) follows its neighbours: moved along its own normal it would blow the surface
    // into a bubble, and left where it is it would stand out of it as a spike.
    {
      const auto edges = edges_of(triangles);
      std::vector<glm::dvec3> sum(cells.size(), glm::dvec3(0));
      std::vector<std::uint32_t> count(cells.size(), 0);
      for (const auto [a, b] : edges) {
        sum[a] += targets[b], ++count[a];
        sum[b] += targets[a], ++count[b];
      }
      std::vector<glm::dvec3> followed = targets;
      for (std::size_t v = 0; v < cells.size(); ++v)
        if (count[v]) {
          const double weight = guided[v] ? options.smoothing : 1.0;
          followed[v] = targets[v] + (sum[v] / double(count[v]) - targets[v]) * weight;
        }
      raw = std::move(targets);
      targets = std::move(followed);
    }
    for (auto& t : targets) t = stored(t);

    if (round < options.split_rounds && (options.max_triangles == 0 || triangles.size() < options.max_triangles)) {
      const auto edges = edges_of(triangles);
      std::vector<double> deviation(edges.size(), 0);
      std::vector<glm::dvec3> midpoint_target(edges.size());
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, edges.size(), 256), [&](const auto& range) {
        Accessors accessor{occupancy.accessor(), (options.interior ? *options.interior : occupancy).accessor()};
        for (std::size_t e = range.begin(); e != range.end(); ++e) {
          const auto [a, b] = edges[e];
          if (glm::distance(cells[a], cells[b]) <= options.min_edge) continue;
          const glm::dvec3 n = normals[a] + normals[b];
          const double length = glm::length(n);
          const glm::dvec3 mid = (cells[a] + cells[b]) * 0.5;
          midpoint_target[e] = (raw[a] + raw[b]) * 0.5;
          if (!target_of(mid, length > 0 ? n / length : glm::dvec3(0), occupancy, accessor, options,
                         (clearance[a] + clearance[b]) / 2, midpoint_target[e]))
            continue;
          midpoint_target[e] = stored(midpoint_target[e]);
          deviation[e] = glm::distance(midpoint_target[e], (raw[a] + raw[b]) * 0.5);
        }
      });
      std::vector<std::uint32_t> split;
      for (std::uint32_t e = 0; e < edges.size(); ++e)
        if (deviation[e] > options.split_deviation) split.push_back(e);
      if (options.max_triangles) {
        // Each split adds about two triangles; keep the largest deviations within the cap.
        const std::size_t room = (options.max_triangles - triangles.size()) / 2;
        if (split.size() > room) {
          std::stable_sort(split.begin(), split.end(),
                           [&](std::uint32_t x, std::uint32_t y) { return deviation[x] > deviation[y]; });
          split.resize(room);
          std::sort(split.begin(), split.end());
        }
      }
      std::map<std::uint64_t, std::uint32_t> midpoints;
      for (const std::uint32_t e : split) {
        const auto [a, b] = edges[e];
        midpoints[edge_key(a, b)] = std::uint32_t(cells.size());
        cells.push_back(stored((cells[a] + cells[b]) * 0.5));
        start_of_all.push_back((start_of_all[a] + start_of_all[b]) * 0.5);
        targets.push_back(midpoint_target[e]);
      }
      r.edges_split += split.size();
      if (!split.empty()) triangles = split_triangles(triangles, midpoints, cells);
    }

    // Move, then pull back the corners of triangles that meet a voxel until none does.
    const std::vector<glm::dvec3> anchor = cells;
    std::vector<std::uint8_t> halvings(cells.size(), 0);
    cells = targets;
    std::vector<std::uint32_t> suspects(triangles.size());
    for (std::uint32_t i = 0; i < suspects.size(); ++i) suspects[i] = i;
    // Triangles around each vertex, to re-test after a pull-back.
    std::vector<std::vector<std::uint32_t>> around(cells.size());
    for (std::uint32_t i = 0; i < triangles.size(); ++i)
      for (int k = 0; k < 3; ++k) around[triangles[i][k]].push_back(i);
    // Two halvings, then a corner goes back to its anchor, where the surface was clear; from the fourth pass on
    // every corner pulled goes straight back. Should a triangle still touch with every corner at its anchor (a
    // split midpoint rounded to a float can), or the passes run out, the whole round is undone.
    bool clear = false;
    for (int pass = 0; pass < 16; ++pass) {
      auto touching = triangles_touching_cells(cells, triangles, suspects, occupancy);
      if (options.interior) {
        const auto inside =
            triangles_touching_cells(cells, triangles, suspects, *options.interior,
                                     std::ldexp(1.0, int(options.interior->level()) - int(occupancy.level())));
        touching.insert(touching.end(), inside.begin(), inside.end());
      }
      // A triangle that turned over (its normal against its normal at the round's start) is pulled back too: a
      // fold would point its corners' normals outwards, and the next round would push them out.
      for (const std::uint32_t i : suspects) {
        const auto& t = triangles[i];
        const glm::dvec3 before = glm::cross(anchor[t[1]] - anchor[t[0]], anchor[t[2]] - anchor[t[0]]);
        const glm::dvec3 after = glm::cross(cells[t[1]] - cells[t[0]], cells[t[2]] - cells[t[0]]);
        const double area = glm::length(before);
        if (area > 0 && glm::dot(before, after) <= 0.25 * area * glm::length(after)) touching.push_back(i);
      }
      if (touching.empty()) {
        clear = true;
        break;
      }
      std::vector<std::uint32_t> pulled;
      for (const std::uint32_t i : touching)
        for (int k = 0; k < 3; ++k)
          if (cells[triangles[i][k]] != anchor[triangles[i][k]]) pulled.push_back(triangles[i][k]);
      if (pulled.empty()) break;  // touching at the anchors themselves
      std::sort(pulled.begin(), pulled.end());
      pulled.erase(std::unique(pulled.begin(), pulled.end()), pulled.end());
      suspects.clear();
      for (const std::uint32_t v : pulled) {
        cells[v] = ++halvings[v] >= 3 || pass >= 3 ? anchor[v] : stored(anchor[v] + (cells[v] - anchor[v]) * 0.5);
        suspects.insert(suspects.end(), around[v].begin(), around[v].end());
      }
      r.pulled_back += pulled.size();
      std::sort(suspects.begin(), suspects.end());
      suspects.erase(std::unique(suspects.begin(), suspects.end()), suspects.end());
    }
    if (!clear) {
      cells = anchor;
      ++r.rounds_undone;
    }
  }

  double moved = 0;
  for (std::size_t v = 0; v < cells.size(); ++v) moved += glm::distance(cells[v], start_of_all[v]);
  r.mean_move = cells.empty() ? 0 : moved / double(cells.size());
  r.triangles = triangles.size();

  ProxyMesh out;
  out.triangles = std::move(triangles);
  out.positions.resize(cells.size());
  for (std::size_t v = 0; v < cells.size(); ++v)
    for (int a = 0; a < 3; ++a) out.positions[v][a] = float(cells[v][a] * to_normalized - 1.0);
  return out;
}

}  // namespace vxp
