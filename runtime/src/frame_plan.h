// The plan of one frame, built on the CPU before the first GL call: which voxel instances are drawn, at which
// level, over which pixels, in which order, and how their passes are batched. Every pass then only follows the
// plan (runtime/src/passes/), and the plan is unit-tested without a GL context.
//
// Culling and level choice: an instance whose grid box lies wholly outside a side of the view frustum is culled
// (no GPU work at all); one smaller on screen than settings.skip_below_pixels is skipped; the others get the
// level whose cells are at most a pixel wide at their nearest point (or settings.lod), or, streaming, the level
// the LevelStreamer has ready for them. Instances are drawn nearest first, so that each one's proxy pre-pass is
// tested against what lies in front.
//
// Batching (the ssbvb mode with the filled-slot draw): the instances, nearest first, are split into layers of
// instances whose screen rectangles do not overlap. Inside a layer every pixel belongs to at most one instance,
// so one proxy pre-pass, one filter dispatch and one billboard draw per package and level (a group) give each
// pixel exactly what that instance's own passes would (no instance hides another one's proxy: no holes where a
// ray misses the nearer instance's voxels). A rectangle's layer is above the layer of every nearer rectangle it
// overlaps, so any two instances that can touch the same pixel are still drawn nearest first: each pre-pass sees
// the G-buffer depth the one-by-one order would show it, and occlusion culling finds the same instances hidden.
// Without batching (settings.batch_instances off, the reference), with the paper's W x H billboard draw, and in
// the raytrace mode, every instance is a layer and a group of its own, nearest first. The points mode has one
// layer: a group per package and level (one instanced draw each), or per instance without batching.
#pragma once

#include <cstdint>
#include <map>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec4.hpp>

#include "vxp/runtime/camera.h"
#include "vxp/runtime/renderer.h"

namespace vxp {

class LevelStreamer;

constexpr std::uint32_t kNoAppendedBits = 0xFFFFFFFFu;
// Appended-point bits of one layer at most (32 MiB); instances beyond append every filled slot (the same frame,
// more billboards).
constexpr std::uint64_t kMaxAppendedBits = std::uint64_t(1) << 28;

// One drawn voxel instance.
struct PlannedInstance {
  const VoxelInstance* instance = nullptr;
  ObjectMatrices m{};
  std::uint32_t level = 0;
  glm::ivec4 rect{0};       // the pixels [xy, zw) its passes stay inside: its grid box's projection, a pixel wider
  double distance = 0;      // eye to the instance's grid bounds (0 inside)
  bool back_faces = false;  // the eye may be inside the proxy or the near plane cuts it: draw its back faces
  bool mirrored = false;    // the model flips handedness: front faces wind clockwise
  bool box_proxy = false;   // ssbvb: the pre-pass draws the proxy's bounding box
  std::uint32_t appended_bit = kNoAppendedBits;  // first bit of its points in its layer's appended-point bits
};

// Entries [begin, end) of FramePlan::instances.
struct InstanceRange {
  std::uint32_t begin = 0, end = 0;
};

// One package at one level inside a layer: one filter dispatch and one billboard draw (ssbvb), one traversal and
// one resolve (raytrace, always a single instance), or one instanced draw (points).
struct PlannedGroup {
  InstanceRange instances;
  std::uint32_t tile_base = 0, tile_count = 0;  // ssbvb: its 8x8 filter tiles in FramePlan::tiles
  std::uint32_t filled_base = 0;                // ssbvb: where its part of the filled list starts
  std::uint32_t draw = 0;                       // ssbvb: its indirect draw command, numbered over the frame
  bool first_of_table = false;  // ssbvb: the first group of the frame to draw its package's level (counts its pages)
};

struct PlannedLayer {
  InstanceRange instances;
  std::uint64_t appended_bits = 0;  // ssbvb: bits its instances take (0: none appended once)
  std::vector<PlannedGroup> groups;
  std::vector<InstanceRange> prepass_draws;  // ssbvb: one pre-pass draw each (one package and level, face setting,
                                             // proxy)
};

struct FramePlan {
  DepthRange depth;
  // The camera's matrices with the identity object (rotation identity, eye at the origin): the uniforms of
  // pixel_ray.glsl for passes that map rays per instance (instance_table.glsl).
  ObjectMatrices view{};
  double camera_fov_y = 40;                // degrees
  std::vector<PlannedInstance> instances;  // in drawing order, which is the frame's instance table
  std::vector<PlannedLayer> layers;
  std::vector<glm::uvec2> tiles;  // ssbvb: the filter's tiles, by tile coordinates
  // ssbvb: how far (in cells of its drawn level) an instance's voxels may lie outside the proxy its pre-pass
  // draws: a fraction of a cell for each level's own proxy, which encloses that level's cubes; two cells for the
  // whole object's, out of which a coarse level's cubes reach (RenderSettings::per_level_proxy).
  double proxy_reach_cells = 0.25;
  // For FrameStats.
  int instances_culled = 0;
  int instances_skipped = 0;
  int instances_box_proxy = 0;
  std::map<std::uint32_t, int> instances_per_level;
  int nearest_level = -1;     // the level of the nearest drawn instance, -1 when none
  std::uint32_t nearest = 0;  // its entry in `instances` (when there is one)
};

// The frame's plan for `scene` from `camera` with `settings` (the image size among them). `streamer`, when
// given, decides the level each instance can be drawn at this frame and is told what it wants (requests only:
// its uploads happen at the end of the frame). Reads only what the packages' tables of contents say.
FramePlan plan_frame(const Scene& scene, const Camera& camera, const RenderSettings& settings,
                     LevelStreamer* streamer = nullptr);

// The level `instance` is drawn at from `camera` without streaming: settings.lod if set (it must be stored), else
// the level whose cells are at most a pixel wide at the instance's nearest point, limited to the stored levels.
std::uint32_t choose_level(const VoxelInstance& instance, const Camera& camera, const RenderSettings& settings);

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
