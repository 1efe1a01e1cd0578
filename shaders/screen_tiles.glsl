// Which 8x8 tiles of the screen hold something this frame, so that a pass runs only where there is something
// (runtime/src/frame_targets.h): the tiles a layer's proxy covers (the pre-pass marks them, the filter skips the
// others), the tiles where a layer's filter found voxels (the slots and billboards read slots only there), and the
// tiles the G-buffer got anything in (smoothing and shading run only there). A mark is the stamp of the frame and
// layer that made it, so stale marks need no clearing (a stale mark costs work, never a wrong pixel: what a mark
// lets a pass read was written this frame).
#include "gpu_contracts.glsl"
layout(std430, binding = BINDING_PROXY_TILES) buffer ProxyTiles { uint proxy_tiles[]; };
layout(std430, binding = BINDING_HIT_TILES) buffer HitTiles { uint hit_tiles[]; };
layout(std430, binding = BINDING_DRAWN_TILES) buffer DrawnTiles { uint drawn_tiles[]; };
uniform uint layer_stamp;   // this frame's layer being drawn
uniform int tiles_per_row;  // tiles along the screen's width

int screen_tile(ivec2 pixel) { return (pixel.y >> 3) * tiles_per_row + (pixel.x >> 3); }
