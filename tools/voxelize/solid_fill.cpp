// --solid: the interior of a closed surface, found by flooding the exterior from the grid's border through
// the voxels that are not set (never by parity counting, which one stray triangle or a hole would flip).
#include <cstdint>
#include <vector>

#include "tools/voxelize/voxelize.h"
#include "vxp/formats/error.h"

namespace vxp {

std::uint64_t fill_interior(VoxelGridSet& grids) {
  const int level = static_cast<int>(grids.grid.finest_level);
  if (level > kMaxSolidLevel)
    throw Error(ErrorKind::usage,
                "--solid works up to level " + std::to_string(kMaxSolidLevel) + " (a dense byte per voxel)");
  const std::int64_t n = std::int64_t(1) << level;
  enum : std::uint8_t { kFree = 0, kSurface = 1, kExterior = 2 };
  std::vector<std::uint8_t> state(static_cast<std::size_t>(n * n * n), kFree);
  auto index = [n](std::int64_t x, std::int64_t y, std::int64_t z) {
    return static_cast<std::size_t>((z * n + y) * n + x);
  };
  for (auto it = grids.surface->cbeginValueOn(); it; ++it) {
    const openvdb::Coord c = it.getCoord();
    if (c.x() >= 0 && c.y() >= 0 && c.z() >= 0 && c.x() < n && c.y() < n && c.z() < n)
      state[index(c.x(), c.y(), c.z())] = kSurface;
  }
  // Sweep every grid line along each axis, both ways, carrying "exterior" through free voxels; the border
  // voxels count as reached from outside. Repeat until a full round changes nothing.
  const std::int64_t stride[3] = {1, n, n * n};
  bool changed = true;
  while (changed) {
    changed = false;
    for (int axis = 0; axis < 3; ++axis) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      for (std::int64_t b = 0; b < n; ++b)
        for (std::int64_t a = 0; a < n; ++a) {
          const std::size_t start = static_cast<std::size_t>(a * stride[u] + b * stride[v]);
          for (int direction = 0; direction < 2; ++direction) {
            bool outside = true;  // beyond the border
            for (std::int64_t i = 0; i < n; ++i) {
              const std::int64_t k = direction == 0 ? i : n - 1 - i;
              std::uint8_t& s = state[start + static_cast<std::size_t>(k * stride[axis])];
              if (s == kFree && outside) {
                s = kExterior;
                changed = true;
              }
              outside = s == kExterior;
            }
          }
        }
    }
  }
  // What is left free is enclosed: add it to the set voxels. Interior voxels get no attributes of their own
  // (a reader gets each grid's background: normal (0, 0, 0), so they are recognisable).
  std::uint64_t interior = 0;
  auto surface = grids.surface->getAccessor();
  for (std::int64_t z = 0; z < n; ++z)
    for (std::int64_t y = 0; y < n; ++y)
      for (std::int64_t x = 0; x < n; ++x)
        if (state[index(x, y, z)] == kFree) {
          surface.setValueOn(openvdb::Coord(static_cast<int>(x), static_cast<int>(y), static_cast<int>(z)));
          ++interior;
        }
  return interior;
}

}  // namespace vxp
