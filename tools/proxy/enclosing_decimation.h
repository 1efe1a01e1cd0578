// Decimation that cannot break enclosure: halfedge collapses (OpenMesh's topology and quadrics) in order of
// quadric error, each taken only if the volume it sweeps holds no occupied cell.
//
// Why the first version fell back: OpenMesh's Decimater with a Hausdorff bound keeps the removed vertices near
// the new surface, not the voxels outside it; on the Bunny at level 9 both tolerances it tried cut into a cell,
// so the undecimated mesh (23,436 triangles for a target of 2,000) was kept. Here the constraint is the
// enclosure itself. Collapsing p into q moves p along the segment to q; each triangle (p, a, b) around p sweeps
// the tetrahedron (p, q, a, b), and the union of those is all the surface passes over. A point outside every
// swept tetrahedron keeps its winding number, so if no occupied cell meets one, every occupied cell stays
// inside (and the surface stays off the cells, since the new triangles (q, a, b) are faces of the tetrahedra).
// A tetrahedron is tested by its faces through p and q (enclosure_check.h, part 2) and, when it is at least a
// cell thick in every direction (else no cube fits inside it), by the cells in its bounding box.
// Collapses that would flip a triangle (a fold) are refused too.
//
// Candidates are checked when they reach the top of the queue, not when queued (OpenMesh's Decimater scores
// every candidate with every module, which is what made the Hausdorff bound slow); a refused candidate comes
// back when a collapse next to it changes its neighbourhood. Deterministic: the order depends only on the mesh.
// Cost: a few tens of ms for 10-20 k triangles at level 6.
#pragma once

#include <cstdint>

#include "level_occupancy.h"
#include "vxp/formats/proxy_mesh.h"

namespace vxp {

struct DecimationReport {
  std::uint64_t triangles_before = 0;
  std::uint64_t triangles = 0;
  std::uint64_t collapses = 0;
  std::uint64_t refused_enclosure = 0;  // candidates whose sweep met an occupied cell
  std::uint64_t refused_fold = 0;       // candidates that would have flipped a triangle
  bool target_met = false;              // triangles <= target
};

// `mesh`: closed, consistently oriented, enclosing `occupancy` (normalized coordinates). Returns a mesh of at
// most about `target_triangles` that still encloses it, or as close to the target as the constraint allows.
ProxyMesh decimate_enclosing(const ProxyMesh& mesh, const LevelOccupancy& occupancy, std::uint32_t target_triangles,
                             DecimationReport* report = nullptr);

}  // namespace vxp
