// The renderer's GPU memory of one image size: the G-buffer (paper 3.3, shaders/gbuffer_outputs.glsl) with its
// depth-stencil, the smoothed normals and the shaded colour; the proxy pre-pass targets; the SSBVB and what the
// filter writes beside it; the per-frame buffers the plan fills (instance table, tiles, draw commands); counters.
// Allocated once for the renderer's size; the per-frame buffers grow on demand.
#pragma once

#include <cstdint>
#include <vector>

#include "vxp/runtime/renderer.h"

namespace vxp {

// A bit per point, so that the filter appends a voxel's point once however many pixels find it
// (ssbvb_filter.comp, appended_bits): grown on demand and cleared before each use.
struct AppendedBits {
  unsigned buffer = 0;
  std::uint64_t words = 0;

  AppendedBits() = default;
  AppendedBits(const AppendedBits&) = delete;
  AppendedBits& operator=(const AppendedBits&) = delete;
  ~AppendedBits();
  // Room for `bits` bits (at least a word), every one cleared.
  void clear(std::uint64_t bits);
  std::uint64_t bytes() const { return words * 4; }
};

struct FrameTargets {
  FrameTargets(int width, int height);
  ~FrameTargets();
  FrameTargets(const FrameTargets&) = delete;
  FrameTargets& operator=(const FrameTargets&) = delete;

  // Replaces the contents of a per-frame buffer with `bytes` bytes (at least 16 allocated).
  static void fill(unsigned buffer, const void* data, std::size_t bytes);
  // The images of the last frame, row 0 at the top.
  FrameImages read() const;
  std::uint64_t bytes() const;

  int width, height;
  // The driver: Mesa's llvmpipe (its measured choices, RenderSettings::billboards_via), its largest point size.
  bool llvmpipe = false;
  float max_point_size = 1;
  // G-buffer: albedo, view position (w: linear depth), normal (w: what drew it), object id, smoothing parameters,
  // material slot (shaders/gbuffer_outputs.glsl); depth-stencil.
  unsigned albedo, position, normal, object, smoothing, material, depth_stencil;
  unsigned materials = 0;     // per frame: the frame's material table (frame_materials.h)
  unsigned smoothed, colour;  // the smoothing and shading passes' outputs
  // The proxy pre-pass targets: the span of the proxy on each pixel's ray (nearest front face, farthest back
  // face), and the instance whose proxy it is.
  unsigned proxy_span, proxy_instance;
  unsigned gbuffer_fbo, smooth_fbo, shade_fbo, prepass_fbo;
  unsigned ssbvb;                         // a slot per pixel (shaders/ssbvb_slot.glsl)
  unsigned filled_pixels;                 // per voxel found, the pixel of the first slot that holds it
  unsigned march_stats, billboard_stats;  // counters (FrameStats)
  // The screen's 8x8 tiles (shaders/screen_tiles.glsl): covered by a layer's proxy, holding its filter's voxels
  // (both marked with the layer's stamp), drawn this frame (cleared each frame).
  unsigned proxy_tiles, hit_tiles, drawn_tiles;
  int tiles_x, tiles_y;
  std::uint32_t stamp = 0;  // the stamp of the layer being drawn; one more for each layer ever drawn
  unsigned instances, instance_seen, tiles, draws;  // per frame: instance table, pre-pass survivors, filter tiles,
                                                    // indirect draws
  AppendedBits appended;                            // a bit per point of each instance of a layer
  unsigned empty_vertex_array;
};

}  // namespace vxp
