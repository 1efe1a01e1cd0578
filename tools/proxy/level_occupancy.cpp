#include "level_occupancy.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>

#include "vxp/formats/lod_points.h"

namespace vxp {

namespace {

using Leaf = openvdb::MaskGrid::TreeType::LeafNodeType;

// The leaf bit of each 9-bit Morton suffix (x in bits 0, 3, 6; y in 1, 4, 7; z in 2, 5, 8).
constexpr std::array<std::uint16_t, 512> leaf_offsets() {
  std::array<std::uint16_t, 512> table{};
  for (std::uint32_t m = 0; m < 512; ++m) {
    std::uint32_t x = 0, y = 0, z = 0;
    for (std::uint32_t b = 0; b < 3; ++b) {
      x |= (m >> (3 * b) & 1u) << b;
      y |= (m >> (3 * b + 1) & 1u) << b;
      z |= (m >> (3 * b + 2) & 1u) << b;
    }
    table[m] = static_cast<std::uint16_t>(x << 6 | y << 3 | z);
  }
  return table;
}
constexpr std::array<std::uint16_t, 512> kLeafOffset = leaf_offsets();

}  // namespace

LevelOccupancy::LevelOccupancy(std::uint32_t level, std::span<const std::uint64_t> codes)
    : level_(level), cell_count_(codes.size()), grid_(openvdb::MaskGrid::create()) {
  // The runs of equal code >> 9, found in parallel chunks (a chunk starts at the first run that begins in it).
  const std::size_t n = codes.size();
  const std::size_t chunks = std::max<std::size_t>(1, std::min<std::size_t>(64, n / 65536));
  std::vector<std::vector<Leaf*>> made(chunks);
  tbb::parallel_for(std::size_t(0), chunks, [&](std::size_t c) {
    std::size_t i = n * c / chunks, end = n * (c + 1) / chunks;
    while (i > 0 && i < n && (codes[i] >> 9) == (codes[i - 1] >> 9)) ++i;  // that run belongs to the chunk before
    while (end < n && end > 0 && (codes[end] >> 9) == (codes[end - 1] >> 9)) ++end;
    while (i < end) {
      const std::uint64_t key = codes[i] >> 9;
      const glm::u32vec3 origin = morton_decode(key << 9);
      auto* leaf = new Leaf(openvdb::Coord(int(origin.x), int(origin.y), int(origin.z)), false);
      for (; i < end && (codes[i] >> 9) == key; ++i) leaf->setValueOn(kLeafOffset[codes[i] & 511u]);
      made[c].push_back(leaf);
    }
  });
  auto& tree = grid_->tree();
  for (auto& list : made)
    for (Leaf* leaf : list) {
      tree.addLeaf(leaf);  // the tree owns it now
      leaves_.push_back(leaf);
    }
}

bool LevelOccupancy::any_in_run(Accessor& accessor, int axis, std::array<int, 3> cell, int lo, int hi) const {
  const int n = static_cast<int>(cells_per_axis());
  for (int a = 0; a < 3; ++a)
    if (a != axis && (cell[a] < 0 || cell[a] >= n)) return false;
  lo = std::max(lo, 0);
  hi = std::min(hi, n - 1);
  // A leaf's bit (x & 7) << 6 | (y & 7) << 3 | (z & 7): word x & 7, bit (y & 7) * 8 + (z & 7).
  for (int block = lo & ~7; block <= hi; block += 8) {
    cell[axis] = block;
    const Leaf* leaf = accessor.probeConstLeaf(openvdb::Coord(cell[0], cell[1], cell[2]));
    if (!leaf) continue;
    const auto& mask = leaf->getValueMask();
    const unsigned from = unsigned(std::max(lo - block, 0)), to = unsigned(std::min(hi - block, 7));
    const std::uint64_t span = (std::uint64_t(2) << to) - (std::uint64_t(1) << from);  // bits from..to
    if (axis == 2) {
      if (mask.getWord<std::uint64_t>(unsigned(cell[0] & 7)) & span << ((cell[1] & 7) * 8)) return true;
    } else if (axis == 1) {
      // Bit y * 8 + z for y in from..to: the bytes of `span`, spread.
      std::uint64_t bits = 0;
      for (unsigned y = from; y <= to; ++y) bits |= std::uint64_t(1) << (y * 8);
      if (mask.getWord<std::uint64_t>(unsigned(cell[0] & 7)) & bits << (cell[2] & 7)) return true;
    } else {
      const unsigned bit = unsigned((cell[1] & 7) * 8 + (cell[2] & 7));
      for (unsigned x = from; x <= to; ++x)
        if (mask.getWord<std::uint64_t>(x) >> bit & 1u) return true;
    }
  }
  return false;
}

double LevelOccupancy::first_occupied(Accessor& accessor, const glm::dvec3& o, const glm::dvec3& d, double s0,
                                      double s1) const {
  const double n = cells_per_axis();
  // Clip to the grid.
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0) {
      if (o[a] < 0 || o[a] >= n) return NAN;
      continue;
    }
    double ta = (0 - o[a]) / d[a], tb = (n - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    s0 = std::max(s0, ta);
    s1 = std::min(s1, tb);
  }
  if (s0 > s1) return NAN;
  // The start cell, taken a hair along the ray so that a start on a cell face picks the cell the ray goes into.
  const glm::dvec3 p = o + d * (s0 + 1e-9);
  glm::ivec3 cell, step;
  glm::dvec3 next, delta;
  for (int a = 0; a < 3; ++a) {
    cell[a] = std::clamp(int(std::floor(p[a])), 0, int(n) - 1);
    if (d[a] > 0) {
      step[a] = 1;
      next[a] = (cell[a] + 1 - o[a]) / d[a];
      delta[a] = 1 / d[a];
    } else if (d[a] < 0) {
      step[a] = -1;
      next[a] = (cell[a] - o[a]) / d[a];
      delta[a] = -1 / d[a];
    } else {
      step[a] = 0;
      next[a] = std::numeric_limits<double>::infinity();
      delta[a] = std::numeric_limits<double>::infinity();
    }
  }
  double s = s0;
  while (s <= s1) {
    if (occupied(accessor, cell.x, cell.y, cell.z)) return s;
    const int a = next.x <= next.y && next.x <= next.z ? 0 : (next.y <= next.z ? 1 : 2);
    s = next[a];
    next[a] += delta[a];
    cell[a] += step[a];
    if (cell[a] < 0 || cell[a] >= int(n)) break;
  }
  return NAN;
}

std::vector<std::uint64_t> parent_codes(std::span<const std::uint64_t> codes) {
  std::vector<std::uint64_t> out;
  out.reserve(codes.size() / 3 + 1);
  for (const std::uint64_t c : codes)
    if (out.empty() || out.back() != c >> 3) out.push_back(c >> 3);
  return out;
}

}  // namespace vxp
