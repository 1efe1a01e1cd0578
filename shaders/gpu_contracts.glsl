// The contract between the renderer's C++ and its shaders: every binding point and every std430 layout size, in
// one file that both sides include (shaders through shader_source's include lines, C++ through
// runtime/src/gpu_contracts.h, which checks its structs against the sizes with static_asserts). Only #define lines
// and comments here (and the guard): the file must read as GLSL and as C++.
#ifndef VXP_GPU_CONTRACTS
#define VXP_GPU_CONTRACTS

// Shader storage buffers.
#define BINDING_POINTS_DECODE_RECORDS 0  // points_decode.comp: packed records in
#define BINDING_POINTS_DECODE_OUTPUT 1   // points_decode.comp: decoded points out
#define BINDING_SSBVB_SLOTS 2            // one point id per pixel (the SSBVB; raytrace: the traced point)
#define BINDING_MARCH_STATS 3            // march_stats.glsl counters
#define BINDING_BILLBOARD_STATS 4        // billboards emitted
#define BINDING_LOOKUP_OCCUPANCY 5       // lookup.glsl: block and cell bits of the stored pages
#define BINDING_FILTER_TILES 6           // the filter dispatch's 8x8 tiles
#define BINDING_FILLED_DRAWS 8           // one indirect draw command per group
#define BINDING_APPENDED_BITS 9          // a bit per point of a layer's instances: appended once
#define BINDING_FRAME_INSTANCES 10       // instance_table.glsl
#define BINDING_SLOT_INSTANCES 11        // the instance of each slot's point
#define BINDING_FILLED_PAIRS 12          // (instance, point) per filled slot, each group in its part
#define BINDING_INSTANCE_SEEN 13         // a word per instance: a pre-pass fragment survived the occlusion test
#define BINDING_SVO_NODES 14             // svo_traversal.glsl: (child_mask, first_child) per node

// Texture units.
#define UNIT_GBUFFER_FIRST 0   // the screen-space passes' G-buffer inputs start here (0, 1, 2)
#define UNIT_GBUFFER_POSITION 1
#define UNIT_POINT_RECORDS 3   // point_fetch.glsl: the level's records as a buffer texture
#define UNIT_LOOKUP_PAGE_TABLE 4
#define UNIT_LOOKUP_CELLS 5

// Image units.
#define IMAGE_PROXY_ENTRY 0  // the pre-pass entry target the filter reads

// std430 layouts (bytes).
#define FRAME_INSTANCE_BYTES 224  // instance_table.glsl FrameInstance
#define DRAW_COMMAND_BYTES 16     // an indirect glDrawArrays command
#define MARCH_STATS_BYTES 16      // march_stats.glsl MarchStats
#define DECODED_POINT_BYTES 64    // points_decode.comp DecodedPoint
#define POINT_RECORD_WORDS 5      // point_record.glsl: 32-bit words a point

// The filter dispatch is (min(tiles, FILTER_TILES_PER_ROW), rows) work groups of 8x8 pixels.
#define FILTER_TILES_PER_ROW 32768
#define FILTER_TILE_PIXELS 8

// The empty slot and the empty lookup cell.
#define EMPTY_POINT 0xFFFFFFFFu

#endif  // VXP_GPU_CONTRACTS
