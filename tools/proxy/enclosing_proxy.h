// The simplify-proxy stage (paper 4.2.1): a simplified, closed, consistently oriented triangle mesh in
// normalized object space [-1, 1]^3 that ENCLOSES every voxel, so that a ray reaching a voxel has entered
// the proxy first (a proxy that cuts into the object is what gave the paper its edge artifacts).
//
// How: the occupancy at a coarse proxy level c (every finest voxel lies in an occupied level-c cell), with
// the cells enclosed by it filled (so the proxy is one solid without an inner cavity surface), is dilated by `margin`
// cells and turned into a level set (OpenVDB topologyToLevelSet), meshed adaptively (volumeToMesh, adaptivity
// `mesh_adaptivity`: flat regions become larger polygons), triangulated and decimated to about `target_triangles` with
// OpenMesh's Decimater (quadric error, bounded by a Hausdorff tolerance of half a cell). Enclosure is then checked
// exactly rather than trusted: no proxy triangle may meet an occupied level-c cell (separating axis test on the closed
// cell), so each connected set of occupied cells is wholly inside or outside, and one cell centre per set must have
// winding number 1. If decimation broke enclosure, a gentler decimation is tried, then none; if even the undecimated
// mesh fails, the uniform mesh (adaptivity 0) is tried, then the margin grows. The result may reach up to margin + 1
// cells beyond [-1, 1]^3.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "vxp/formats/lod_points.h"
#include "vxp/formats/proxy_mesh.h"

namespace vxp {

struct ProxyOptions {
  std::uint32_t proxy_level = 6;          // occupancy level c (clamped to the points' level)
  std::uint32_t target_triangles = 2000;  // decimation target (0: no decimation)
  std::uint32_t margin = 1;               // dilation in level-c cells before meshing
  double mesh_adaptivity = 0.1;           // volumeToMesh's, tried before uniform meshing (0: uniform only)
};

struct ProxyReport {
  std::uint32_t proxy_level = 0;
  std::uint32_t margin = 0;
  double mesh_adaptivity = 0;  // of the mesh that was decimated: options.mesh_adaptivity, or 0 where it did not enclose
  std::uint64_t triangles_before_decimation = 0;
  std::uint64_t triangles = 0;
  double volume = 0;       // enclosed volume, normalized units
  bool decimated = false;  // false when decimation had to be given up to keep enclosure
};

// Builds the proxy from the points of level `level` (cells in Morton order, as in lod_points).
// Throws vxp::Error (bad_input) for an empty point set.
ProxyMesh build_enclosing_proxy(std::span<const PointRecord> points, std::uint32_t level, const ProxyOptions& options,
                                ProxyReport* report = nullptr);

// Generalized winding number of `mesh` at `p` (Jacobson et al. 2013): 1 inside a closed outward mesh, 0
// outside (on the surface itself the value jumps and is not meaningful).
double winding_number(const ProxyMesh& mesh, const std::array<double, 3>& p);

// True if every undirected edge is used by exactly two triangles, once in each direction (closed, manifold
// along edges, consistently oriented).
bool is_closed_and_consistently_oriented(const ProxyMesh& mesh);

// Signed volume (positive for an outward-oriented closed mesh).
double signed_volume(const ProxyMesh& mesh);

}  // namespace vxp
