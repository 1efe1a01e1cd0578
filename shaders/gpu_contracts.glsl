// The contract between the renderer's C++ and its shaders: every binding point and every std430 layout size, in
// one file that both sides include (shaders through shader_source's include lines, C++ through
// runtime/src/gpu_contracts.h, which checks its structs against the sizes with static_asserts). Only #define lines
// and comments here (and the guard): the file must read as GLSL and as C++.
#ifndef VXP_GPU_CONTRACTS
#define VXP_GPU_CONTRACTS

// Shader storage buffers.
#define BINDING_POINTS_DECODE_OUTPUT 1   // points_decode.comp: decoded points out
#define BINDING_SSBVB_SLOTS 2            // the SSBVB: a Slot (below) per pixel (raytrace: the traced voxel)
#define BINDING_MARCH_STATS 3            // march_stats.glsl counters
#define BINDING_BILLBOARD_STATS 4        // billboards emitted
#define BINDING_LOOKUP_PAGE_TABLE 5      // lookup.glsl: a word per page
#define BINDING_FILTER_TILES 6           // the filter dispatch's 8x8 tiles
#define BINDING_LOOKUP_PAGE_RECORDS 7    // lookup.glsl (paged): per resident page its first block and block bits
#define BINDING_FILLED_DRAWS 8           // one indirect draw command per group
#define BINDING_APPENDED_BITS 9          // a bit per point of a layer's instances: appended once
#define BINDING_FRAME_INSTANCES 10       // instance_table.glsl
#define BINDING_LOOKUP_BLOCKS 11         // lookup.glsl (paged): 3 words per non-empty block
#define BINDING_FILLED_PIXELS 12         // per group's part: the pixel of the first slot of each voxel found
#define BINDING_INSTANCE_SEEN 13         // a word per instance: a pre-pass fragment survived the occlusion test
#define BINDING_SVO_NODES 14             // svo_traversal.glsl: (child_mask, first_child) per node
#define BINDING_PROBE_CELLS 15           // lookup_probe.comp: cells in
#define BINDING_PROBE_IDS 16             // lookup_probe.comp: ids out
#define BINDING_PROXY_TILES 17           // screen_tiles.glsl: tiles a layer's proxy covers (its stamp)
#define BINDING_HIT_TILES 18             // screen_tiles.glsl: tiles where a layer's filter found voxels (its stamp)
#define BINDING_DRAWN_TILES 19           // screen_tiles.glsl: tiles the G-buffer got anything in this frame
#define BINDING_FRAME_MATERIALS 20       // deferred_shading.frag: the frame's material table (FrameMaterial)

// Texture units.
#define UNIT_GBUFFER_FIRST 0   // the screen-space passes' G-buffer inputs: 0 normals (smoothing), albedo (shading)
#define UNIT_GBUFFER_POSITION 1
#define UNIT_GBUFFER_THIRD 2   // smoothing: its parameters; shading: the smoothed normals
#define UNIT_GBUFFER_OBJECT 3  // smoothing: the object ids
#define UNIT_GBUFFER_MATERIAL 3  // shading: the material slots
#define UNIT_POINT_SURFACE 3   // point_fetch.glsl: the level's points, buffer textures
#define UNIT_POINT_COLOUR 4
#define UNIT_POINT_MATERIAL 5
#define UNIT_POINT_CELLS 6
#define UNIT_LOOKUP_BLOCKS 7   // lookup.glsl (sparse): the block texture
#define UNIT_MESH_TEXTURE 8    // mesh.frag: the base-colour texture (and alpha) of the triangles drawn

// Image units.
#define IMAGE_PROXY_SPAN 0      // the pre-pass targets the filter reads: entry and exit depth
#define IMAGE_PROXY_INSTANCE 1  // and the instance of the proxy there

// std430 layouts (bytes).
#define FRAME_INSTANCE_BYTES 240  // instance_table.glsl FrameInstance
#define DRAW_COMMAND_BYTES 16     // an indirect glDrawArrays command
#define MARCH_STATS_BYTES 32      // march_stats.glsl MarchStats
#define DECODED_POINT_BYTES 64    // points_decode.comp DecodedPoint
#define SLOT_BYTES 16             // an SSBVB slot: point, instance, cell (x | y << 16, z)
#define FRAME_MATERIAL_BYTES 32   // deferred_shading.frag FrameMaterial

// The filter dispatch is (min(tiles, FILTER_TILES_PER_ROW), rows) work groups of 8x8 pixels.
#define FILTER_TILES_PER_ROW 32768
#define FILTER_TILE_PIXELS 8

// The empty slot and the empty lookup cell.
#define EMPTY_POINT 0xFFFFFFFFu
// A G-buffer material slot (and an object's material base) for what has no material table: the plain model.
#define NO_MATERIAL 0xFFFFFFFFu
// Cells of a lookup block (4^3, a Morton run).
#define LOOKUP_BLOCK_CELLS 64

#endif  // VXP_GPU_CONTRACTS
