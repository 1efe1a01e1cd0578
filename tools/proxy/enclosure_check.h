// The exact enclosure check of a proxy against the occupied cells of one level: the proxy ENCLOSES the level
// when every occupied cell, as a closed cube, lies inside it. Three parts, all of which must hold:
//
// 1. The mesh is closed, manifold along its edges and consistently oriented (each undirected edge is used by
//    exactly two triangles, once in each direction).
// 2. No triangle meets an occupied cell: each triangle is clipped to every column of cells (x, y) its bounding
//    box crosses and the z-range of the clipped polygon is tested against the column's occupancy bits. Cells
//    are grown by kClearanceCells on every side, so the test is conservative against double rounding (about
//    1e-13 cells here): a triangle closer to a voxel than that is refused. Each occupied cube is then wholly
//    on one side of the surface.
// 3. The winding number at the centre of EVERY occupied cell is exactly 1: the signed crossings of the
//    column line through the centre above it, each triangle's covered column centres found with exact integer
//    orientation tests (positions taken in units of 2^-40 normalized, products in 128 bits) and a top-left
//    rule, so that a centre on a shared edge or vertex is counted exactly once. Given part 2 no crossing is
//    within half a cell of a centre, so the crossing heights need no exact arithmetic.
//
// Part 3 checks every cell rather than one per connected component (as the first version did): it costs a
// sort of the crossings, not a labelling of the components. Cost, Bunny level 11 (14.3 M cells), a proxy of
// about 40 k triangles: see level_proxies.h for the measured figures. Parallel (TBB); the result does not
// depend on the thread count.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "level_occupancy.h"
#include "vxp/formats/proxy_mesh.h"

namespace vxp {

// How much every occupied cell is grown (on each side, in cells of its level) in part 2.
inline constexpr double kClearanceCells = 1e-6;

struct EnclosureReport {
  bool closed = false;                   // part 1
  std::uint64_t triangles_touching = 0;  // part 2: triangles that meet an occupied cell
  std::uint64_t cells_outside = 0;       // part 3: occupied cells whose centre has a winding number other than 1
  std::uint64_t cells_checked = 0;
  bool encloses() const { return closed && triangles_touching == 0 && cells_outside == 0; }
};

// All three parts on `mesh` (normalized coordinates) against `occupancy`. Part 3 is skipped (cells_checked 0)
// when part 1 or 2 fails: without them a winding number does not decide a cube.
EnclosureReport check_enclosure(const ProxyMesh& mesh, const LevelOccupancy& occupancy);

// Part 1 alone.
bool is_closed_and_consistently_oriented(const ProxyMesh& mesh);

// Part 2 on some triangles: the mesh's vertices in cells of some level ((p + 1) 2^(level - 1)), times `scale` to
// be cells of the occupancy's level; `triangles` the indices of the triangles to test. Returns those that meet an
// occupied cell, ascending.
std::vector<std::uint32_t> triangles_touching_cells(std::span<const glm::dvec3> cell_positions,
                                                    std::span<const std::array<std::uint32_t, 3>> mesh_triangles,
                                                    std::span<const std::uint32_t> triangles,
                                                    const LevelOccupancy& occupancy, double scale = 1.0);

// Part 2 for one triangle given in cells: true if it meets an occupied cell grown by kClearanceCells.
bool triangle_touches_cells(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c,
                            const LevelOccupancy& occupancy, LevelOccupancy::Accessor& accessor);

// Normalized position -> cells of `level`.
inline glm::dvec3 to_cells(const std::array<float, 3>& p, std::uint32_t level) {
  const double scale = std::ldexp(1.0, int(level) - 1);
  return {(double(p[0]) + 1.0) * scale, (double(p[1]) + 1.0) * scale, (double(p[2]) + 1.0) * scale};
}
std::vector<glm::dvec3> to_cells(const ProxyMesh& mesh, std::uint32_t level);

}  // namespace vxp
