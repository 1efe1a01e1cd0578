#include "proxy_test_support.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <set>

#include "tools/proxy/enclosing_proxy.h"
#include "tools/svo/package_stages.h"
#include "vxp/formats/lod_points.h"

namespace vxp::test {

std::vector<std::uint64_t> block_cells(std::uint32_t lo, std::uint32_t hi) {
  std::vector<std::uint64_t> codes;
  for (std::uint32_t z = lo; z < hi; ++z)
    for (std::uint32_t y = lo; y < hi; ++y)
      for (std::uint32_t x = lo; x < hi; ++x) codes.push_back(morton_code(x, y, z));
  std::sort(codes.begin(), codes.end());
  return codes;
}

std::vector<std::uint64_t> cells_of(std::span<const glm::u32vec3> cells) {
  std::vector<std::uint64_t> codes;
  for (const auto& c : cells) codes.push_back(morton_code(c.x, c.y, c.z));
  std::sort(codes.begin(), codes.end());
  codes.erase(std::unique(codes.begin(), codes.end()), codes.end());
  return codes;
}

ProxyMesh box_in_cells(std::uint32_t level, double lo, double hi) {
  const double to_normalized = std::ldexp(1.0, 1 - int(level));
  const float a = float(lo * to_normalized - 1.0), b = float(hi * to_normalized - 1.0);
  ProxyMesh m;
  for (int i = 0; i < 8; ++i) m.positions.push_back({i & 1 ? b : a, i & 2 ? b : a, i & 4 ? b : a});
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

VoxelLevels voxel_levels(const VoxelGridSet& grids) {
  const SparseVoxelOctree svo = octree_of(grids);
  VoxelLevels out;
  for (const auto& level : svo.levels) out.codes.push_back(level.codes);
  return out;
}

std::uint64_t corners_outside(const ProxyMesh& proxy, std::span<const std::uint64_t> codes, std::uint32_t level,
                              std::size_t sample) {
  std::set<std::array<std::uint32_t, 3>> corners;
  const std::size_t step = std::max<std::size_t>(1, codes.size() / std::max<std::size_t>(sample, 1));
  for (std::size_t i = 0; i < codes.size(); i += step) {
    const glm::u32vec3 c = morton_decode(codes[i]);
    for (std::uint32_t k = 0; k < 8; ++k) corners.insert({c.x + (k & 1u), c.y + (k >> 1 & 1u), c.z + (k >> 2)});
  }
  const double h = std::ldexp(1.0, 1 - int(level));
  const std::vector<std::array<std::uint32_t, 3>> list(corners.begin(), corners.end());
  std::atomic<std::uint64_t> outside{0};
  tbb::parallel_for(std::size_t(0), list.size(), [&](std::size_t i) {
    const auto& c = list[i];
    if (winding_number(proxy, {c[0] * h - 1, c[1] * h - 1, c[2] * h - 1}) < 0.5 - 1e-9) ++outside;
  });
  return outside;
}

}  // namespace vxp::test
