// The gap between a proxy and the voxels of one level, as the SSBVB filter meets it: the empty cells a ray
// crosses from where the proxy lets it start to the first voxel, and from the last voxel to where the proxy
// lets it stop. CPU only; it predicts the filter's steps without rendering.
//
// Views: orthographic, along the 26 directions of the cube's faces, edges and corners; in each a square of
// rays_per_axis^2 parallel rays over the proxy's projected bounding box. Each ray's entry is the nearest
// front-facing proxy triangle it crosses (what the pre-pass keeps under back-face culling and a depth test),
// its exit the farthest back-facing one (where a ray ends once the filter stops at the proxy's far side). From
// the entry a 3D DDA through the level's cells finds the first occupied cell; from the exit, backwards, the last.
// Every distance is along the ray, in cells of the level:
// - front: entry to the first occupied cell (rays that hit);
// - back: the last occupied cell's far side to the exit (rays that hit);
// - miss: entry to exit, for rays that enter the proxy and hit nothing (what such a ray marches in vain).
// Rays are sampled, so this is a measure, not a check (enclosure_check.h is the check); the same proxy and
// options give the same numbers on any thread count.
//
// Cost: triangles are scan-converted per view, so about (triangles + covered rays) x 26, plus the DDA steps
// (the gaps themselves, and the inside length of each missing ray). Bunny level 11, 40 k triangles, 128^2
// rays a view: see level_proxies.h.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include <nlohmann/json.hpp>

#include "level_occupancy.h"
#include "vxp/formats/proxy_mesh.h"

namespace vxp {

struct GapOptions {
  std::uint32_t rays_per_axis = 128;  // per view
  // The views' ray directions (any length); empty: the 26 above.
  std::vector<glm::dvec3> directions;
};

struct GapStatistics {
  std::uint64_t count = 0;
  double mean = 0, median = 0, p95 = 0, max = 0;  // cells of the level
};

struct ProxyGap {
  std::uint32_t level = 0;
  std::uint64_t rays = 0;           // cast, over all views
  std::uint64_t rays_entering = 0;  // that cross a front-facing proxy triangle
  std::uint64_t rays_hitting = 0;   // of those, that reach an occupied cell before the exit
  // Rays whose entry lies inside an occupied cell (a proxy that does not enclose; counted in front with 0).
  std::uint64_t entries_inside_voxels = 0;
  GapStatistics front, back, miss;
};

ProxyGap measure_proxy_gap(const ProxyMesh& proxy, const LevelOccupancy& occupancy, const GapOptions& options = {});

nlohmann::json gap_json(const ProxyGap& gap);

}  // namespace vxp
