// The layering of instances' screen rectangles for the batched passes (runtime/src/instance_batches.h).
#include <gtest/gtest.h>

#include <random>

#include "runtime/src/instance_batches.h"

using namespace vxp;

namespace {
bool empty(const glm::ivec4& r) { return r.z <= r.x || r.w <= r.y; }
// Two rectangles share a pixel.
bool overlap(const glm::ivec4& a, const glm::ivec4& b) {
  return !empty(a) && !empty(b) && a.x < b.z && b.x < a.z && a.y < b.w && b.y < a.w;
}
}  // namespace

TEST(OverlapLayers, DisjointRectanglesShareALayerAndOverlappingOnesStackInOrder) {
  const std::vector<glm::ivec4> rects = {
      {0, 0, 10, 10}, {10, 0, 20, 10}, {5, 5, 15, 15}, {0, 0, 4, 4}, {30, 30, 30, 40}};
  const std::vector<std::uint32_t> layers = overlap_layers(rects, 64, 64);
  EXPECT_EQ(layers, (std::vector<std::uint32_t>{0, 0, 1, 1, 0})) << "touching edges do not overlap; empty is free";
}

// Random rectangles over several bins: no two of a layer overlap, and an overlapping later one is in a higher
// layer than the earlier, with the layer as low as that allows.
TEST(OverlapLayers, RandomRectanglesKeepOrderAndNeverShareALayerWhenOverlapping) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> pos(-20, 300), size(0, 90);
  std::vector<glm::ivec4> rects;
  for (int i = 0; i < 400; ++i) {
    const int x = pos(rng), y = pos(rng);
    const int x0 = std::clamp(x, 0, 256), y0 = std::clamp(y, 0, 200);  // as screen_rect clamps them
    rects.push_back({x0, y0, std::clamp(x + size(rng), x0, 256), std::clamp(y + size(rng), y0, 200)});
  }
  const std::vector<std::uint32_t> layers = overlap_layers(rects, 256, 200);
  for (std::size_t i = 0; i < rects.size(); ++i) {
    std::uint32_t lowest = 0;
    for (std::size_t j = 0; j < i; ++j)
      if (overlap(rects[i], rects[j])) {
        ASSERT_GT(layers[i], layers[j]) << i << " after " << j;
        lowest = std::max(lowest, layers[j] + 1);
      }
    ASSERT_EQ(layers[i], lowest) << i;
  }
}

TEST(RectTiles, EachTouchedTileOnceAndTheScratchLeftClear) {
  std::vector<std::uint8_t> seen(4 * 3, 0);
  std::vector<glm::uvec2> tiles;
  const glm::ivec4 rects[] = {{0, 0, 9, 8}, {7, 0, 16, 8}, {25, 17, 32, 24}, {3, 3, 3, 9}};
  append_rect_tiles(rects, 4, 30, 20, 8, seen, tiles);
  EXPECT_EQ(tiles, (std::vector<glm::uvec2>{{0, 0}, {1, 0}, {3, 2}}));
  EXPECT_EQ(std::count(seen.begin(), seen.end(), 0), 12);
}
