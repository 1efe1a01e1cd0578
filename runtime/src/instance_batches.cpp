#include "instance_batches.h"

#include <algorithm>

namespace vxp {

namespace {
bool overlap(const glm::ivec4& a, const glm::ivec4& b) { return a.x < b.z && b.x < a.z && a.y < b.w && b.y < a.w; }
bool empty(const glm::ivec4& r) { return r.z <= r.x || r.w <= r.y; }
}  // namespace

std::vector<std::uint32_t> overlap_layers(const std::vector<glm::ivec4>& rects, int width, int height) {
  // Rectangles are filed in every 64-pixel bin they touch; a new one is tested exactly against those filed in its
  // bins (a rectangle filed in several of them is tested more than once, which max() does not mind).
  constexpr int kBin = 64;
  const int bins_x = std::max((width + kBin - 1) / kBin, 1), bins_y = std::max((height + kBin - 1) / kBin, 1);
  std::vector<std::vector<std::uint32_t>> bins(std::size_t(bins_x) * bins_y);
  std::vector<std::uint32_t> layers(rects.size(), 0);
  for (std::size_t i = 0; i < rects.size(); ++i) {
    const glm::ivec4& r = rects[i];
    if (empty(r)) continue;
    const int bx0 = std::clamp(r.x / kBin, 0, bins_x - 1), bx1 = std::clamp((r.z - 1) / kBin, 0, bins_x - 1);
    const int by0 = std::clamp(r.y / kBin, 0, bins_y - 1), by1 = std::clamp((r.w - 1) / kBin, 0, bins_y - 1);
    std::uint32_t layer = 0;
    for (int by = by0; by <= by1; ++by)
      for (int bx = bx0; bx <= bx1; ++bx)
        for (std::uint32_t j : bins[std::size_t(by) * bins_x + bx])
          if (layers[j] + 1 > layer && overlap(rects[j], r)) layer = layers[j] + 1;
    layers[i] = layer;
    for (int by = by0; by <= by1; ++by)
      for (int bx = bx0; bx <= bx1; ++bx) bins[std::size_t(by) * bins_x + bx].push_back(static_cast<std::uint32_t>(i));
  }
  return layers;
}

void append_rect_tiles(const glm::ivec4* rects, std::size_t count, int width, int height, int tile,
                       std::vector<std::uint8_t>& seen, std::vector<glm::uvec2>& tiles) {
  const int tiles_x = (width + tile - 1) / tile, tiles_y = (height + tile - 1) / tile;
  const std::size_t first = tiles.size();
  for (std::size_t i = 0; i < count; ++i) {
    const glm::ivec4& r = rects[i];
    if (empty(r)) continue;
    const int tx1 = std::min((r.z - 1) / tile, tiles_x - 1), ty1 = std::min((r.w - 1) / tile, tiles_y - 1);
    for (int ty = std::max(r.y / tile, 0); ty <= ty1; ++ty)
      for (int tx = std::max(r.x / tile, 0); tx <= tx1; ++tx) {
        std::uint8_t& s = seen[std::size_t(ty) * tiles_x + tx];
        if (!s) {
          s = 1;
          tiles.emplace_back(tx, ty);
        }
      }
  }
  for (std::size_t i = first; i < tiles.size(); ++i) seen[std::size_t(tiles[i].y) * tiles_x + tiles[i].x] = 0;
}

}  // namespace vxp
