// Tightening: the proxy of level L from the proxy of level L - 1, pulled in to the cells of level L.
//
// Why: a proxy meshed at one coarse level has a gap of a cell or two of that level, which doubles in cells of
// every finer level (a level-6 proxy leaves up to ~64 empty cells before the voxels at level 11). Meshing each
// fine level from its own cells would be exact but costs millions of triangles; the coarser proxy already has
// the shape and the topology, and only needs to come a cell or two closer.
//
// The proxy of L - 1 encloses the cells of L - 1, so it encloses those of L (each lies in its parent). Then, a
// few rounds of:
// 1. Target: each vertex is cast along its inward (area-weighted) normal through the level's cells; its target
//    is `clearance` cells before the first occupied cell the ray meets, at most `max_move` cells in.
// 2. Refinement (first rounds): an edge longer than `min_edge` whose midpoint's target lies more than
//    `split_deviation` cells from the chord of its ends' targets is split at its midpoint (red-green, so the mesh
//    stays closed and conforming); splitting leaves the surface where it is.
// 3. Move every vertex to its target; then every triangle that meets an occupied cell (enclosure_check.h,
//    part 2) has its corners pulled halfway back towards where they started the round, and again, until none
//    does (after eight halvings a corner is back where it started, where the surface was clear).
// Step 3 keeps every voxel off the surface, not inside it: a move could carry the surface over a whole voxel
// component without touching it (a floating speck), so the caller checks the result exactly (all three parts of
// enclosure_check.h) and keeps the proxy of L - 1 where that fails (level_proxies.h).
//
// Triangles grow about twice a level (an edge is split where the voxels curve away from its chord by more
// than `split_deviation`); `max_triangles` caps it. Deterministic: every step is a function of the mesh and the
// cells, whatever the thread count.
#pragma once

#include <cstdint>

#include <nlohmann/json.hpp>

#include "level_occupancy.h"
#include "vxp/formats/proxy_mesh.h"

namespace vxp {

struct TightenOptions {
  double clearance = 0.75;        // cells of the level between a tightened vertex and the first voxel behind it
  double max_move = 6;            // cells a vertex moves in at most, per round
  double split_deviation = 0.75;  // cells; see above
  double min_edge = 4;            // cells: shorter edges are not split
  // How far a vertex's target goes towards the mean of its neighbours' (0: not at all, 1: all the way): smooths
  // away the spikes that a vertex held back while its neighbours moved in would leave. A vertex with no voxel
  // within reach goes all the way.
  double smoothing = 0.25;
  std::uint32_t rounds = 2;
  std::uint32_t split_rounds = 2;   // of the rounds, those that refine first
  std::uint32_t max_triangles = 0;  // refinement stops beyond this many triangles (0: no limit)
  // Cells of a coarser level enclosed by the voxels (enclosed_cells): the surface stays out of them too, so that
  // it cannot dive through a hole in the voxel shell into the object's empty inside. Null: none.
  const LevelOccupancy* interior = nullptr;
};

struct TightenReport {
  std::uint64_t triangles_before = 0;
  std::uint64_t triangles = 0;
  std::uint64_t edges_split = 0;
  std::uint64_t pulled_back = 0;    // vertex halvings in step 3, over all rounds
  std::uint64_t rounds_undone = 0;  // rounds whose pull-backs did not settle, so every vertex went back
  double mean_move = 0;             // cells, per vertex, over the whole tightening
};

// `coarser`: a closed, consistently oriented proxy that encloses the cells of `occupancy.level() - 1` (normalized
// coordinates). Returns the tightened proxy, not yet checked for part 3.
ProxyMesh tighten_proxy(const ProxyMesh& coarser, const LevelOccupancy& occupancy, const TightenOptions& options,
                        TightenReport* report = nullptr);

}  // namespace vxp
