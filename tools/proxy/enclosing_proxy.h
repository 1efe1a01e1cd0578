// The meshed proxy of one coarse level (paper 4.2.1): a simplified, closed, consistently oriented triangle mesh
// in normalized object space [-1, 1]^3 that ENCLOSES every cell of the level, so that a ray reaching a voxel has
// entered the proxy first (a proxy that cuts into the object is what gave the paper its edge artifacts). The
// proxies of finer levels are tightened from these (proxy_tightening.h, level_proxies.h).
//
// How: the level's occupied cells (at most level 8: a dense bitmap, 16 M bits) are closed by `closing` cells
// (dilated, the inside filled where no empty path joins it to the outside, eroded back), so that holes in a
// scanned shell are sealed and the proxy is one solid without an inner cavity surface; then dilated by `margin`
// cells and turned into a level set (OpenVDB topologyToLevelSet), meshed adaptively (volumeToMesh, adaptivity
// `mesh_adaptivity`: flat regions become larger polygons) and triangulated. The mesh is checked exactly
// (enclosure_check.h) against the closed cells; where it cuts into one, the uniform mesh (adaptivity 0) is tried,
// then the margin grows (at most 3 more cells). The mesh that encloses is decimated to about `target_triangles`
// by collapses that cannot break enclosure (enclosing_decimation.h), so the target is met or the report says by
// how much it was not; the caller checks the result exactly again (level_proxies.h). The result may reach up to
// closing + margin + 1 cells beyond the cells.
//
// Cost (Bunny, level 6, 2 cores): about 0.3-0.7 s, most of it the decimation's sweep tests and the checks.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "enclosing_decimation.h"
#include "vxp/formats/proxy_mesh.h"

namespace vxp {

struct ProxyOptions {
  // The finest level that is meshed from its own cells (clamped to 8 and to the package's finest level); the
  // levels above it are tightened from the level below.
  std::uint32_t proxy_level = 6;
  std::uint32_t target_triangles = 2000;  // decimation target of each meshed level (0: no decimation)
  std::uint32_t margin = 1;               // dilation in cells of the level before meshing
  double mesh_adaptivity = 0.1;           // volumeToMesh's, tried before uniform meshing (0: uniform only)
  // Cells of a meshed level by which its cells are closed (dilated, filled, eroded) before meshing: seals holes
  // in a scanned shell up to twice as wide, so that the proxy has no inner surface behind them.
  std::uint32_t closing = 2;
  // Cells of a tightened level between its proxy and the first voxel behind each vertex (proxy_tightening.h).
  double clearance = 0.75;
  // Measure each level's gap (proxy_gap.h) and put it in the stage's record: about a tenth of a second a level.
  bool measure_gap = false;
};

struct MeshedProxyReport {
  std::uint32_t level = 0;
  std::uint32_t margin = 0;
  double mesh_adaptivity = 0;  // of the mesh that was decimated: options.mesh_adaptivity, or 0 where it did not enclose
  std::uint64_t triangles_meshed = 0;
  DecimationReport decimation;
};

// The meshed proxy of `level` from its occupied cells (`codes`: ascending Morton codes, level <= 8).
// Throws vxp::Error (bad_input) for an empty level, (environment) if no margin up to margin + 3 encloses.
ProxyMesh build_meshed_proxy(std::span<const std::uint64_t> codes, std::uint32_t level, const ProxyOptions& options,
                             MeshedProxyReport* report = nullptr);

// The cells of `level` (at most 8) deep inside the object: enclosed by its cells dilated by `closing` (no path of
// empty cells through faces joins them to the outside of the grid) and not within `closing` cells of one.
// Ascending Morton codes. The proxies of finer levels stay out of them (proxy_tightening.h).
std::vector<std::uint64_t> interior_cells(std::span<const std::uint64_t> codes, std::uint32_t level,
                                          std::uint32_t closing);

// Generalized winding number of `mesh` at `p` (Jacobson et al. 2013): 1 inside a closed outward mesh, 0
// outside (on the surface itself the value jumps and is not meaningful).
double winding_number(const ProxyMesh& mesh, const std::array<double, 3>& p);

// Signed volume (positive for an outward-oriented closed mesh).
double signed_volume(const ProxyMesh& mesh);

}  // namespace vxp
