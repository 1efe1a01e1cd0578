// How the renderer batches the SSBVB passes of many voxel instances (issue 7): the planned instances, nearest
// first, are split into layers of instances whose screen rectangles do not overlap. Inside a layer every pixel
// belongs to at most one instance, so one proxy pre-pass, one filter dispatch and one billboard draw per
// package and level give each pixel exactly what that instance's own passes would (no instance hides another
// one's proxy: no holes where a ray misses the nearer instance's voxels). A rectangle's layer is above the
// layer of every nearer rectangle it overlaps, so any two instances that can touch the same pixel are still
// drawn nearest first: each pre-pass sees the G-buffer depth the per-instance order would show it, and
// occlusion culling finds the same instances hidden. CPU only, no GL.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec4.hpp>

namespace vxp {

// The layer of each rectangle [x0, y0) .. [x1, y1) (pixels inside a width x height viewport), given in draw
// order: 0 when it overlaps no earlier rectangle, else 1 + the highest layer of the earlier ones it overlaps.
// Empty rectangles overlap nothing. Cost: the rectangles times those sharing a 64-pixel bin with them.
std::vector<std::uint32_t> overlap_layers(const std::vector<glm::ivec4>& rects, int width, int height);

// The tiles (pixel tiles of `tile` x `tile`, by tile coordinates) that any of `rects` touches, each once,
// appended to `tiles` in the order first touched. `seen` is scratch of one byte per tile of the viewport,
// all zero on entry and left zero.
void append_rect_tiles(const glm::ivec4* rects, std::size_t count, int width, int height, int tile,
                       std::vector<std::uint8_t>& seen, std::vector<glm::uvec2>& tiles);

}  // namespace vxp
