#pragma once

namespace vxp {

// Sets glibc's heap up for a process that renders and streams voxel levels (vxp render, vxp bench). A no-op
// outside glibc. Engines that embed the runtime may want the same (mallopt, or the MALLOC_MMAP_THRESHOLD_ and
// MALLOC_TRIM_THRESHOLD_ environment variables).
//
// The mmap threshold is fixed. glibc starts by serving blocks of 128 KiB and more with mmap, but each time such
// a block is freed it raises the threshold to that block's size (up to 32 MiB). Streaming frees and allocates
// blocks of a level's size all the time (decoded points and lookup pages, and, on a software driver such as
// llvmpipe, the GL buffers and textures themselves): after the first eviction they come from the heap, which
// fragments and grows with every upload/evict (scripts/soak 10000 29.528: 27 uploads and 15 evictions at a
// steady 24.6 MiB of points and lookup tables, RSS 251.5 MiB at frame 1001 and 288.8 MiB at the end; with the
// threshold fixed, 245.8 and 247.1 MiB).
//
// The trim threshold is raised to 64 MiB. Fixing the mmap threshold also stops glibc raising its trim threshold
// with it, which then stays at 128 KiB: the heap's top is given back to the system whenever that much of it is
// free. llvmpipe allocates a scene's bins in 64 KiB blocks and frees them when the scene is drawn, so every
// scene of many triangles grew the heap again, page fault by page fault (the 4096-bunny grid's batched frame at
// 640x360: 4.0 s, 3.4 s of it in the pre-passes; 0.9 s with the heap's top kept; docs/BENCHMARKS.md). The soak
// keeps about 10 MiB more, as steadily: 228.5 MiB at frame 1, 256.6 at frame 1001, 257.6 at frame 10000.
void tune_heap_for_rendering();

}  // namespace vxp
