#pragma once

namespace vxp {

// Fixes glibc's mmap threshold for a process that streams voxel levels (vxp render, vxp bench).
//
// glibc starts by serving blocks of 128 KiB and more with mmap, but each time such a block is freed it raises the
// threshold to that block's size (up to 32 MiB). Streaming frees and allocates blocks of a level's size all the
// time (decoded points and lookup pages, and, on a software driver such as llvmpipe, the GL buffers and textures
// themselves): after the first eviction they come from the heap, which fragments and grows with every
// upload/evict (scripts/soak 10000 29.528: 27 uploads and 15 evictions at a steady 24.6 MiB of points and lookup
// tables, RSS 251.5 MiB at frame 1001 and 288.8 MiB at the end; with the threshold fixed, 245.8 and 247.1 MiB).
// Setting the threshold turns the raising off. A no-op outside glibc. Engines that embed the runtime and stream
// under a budget may want the same (mallopt(M_MMAP_THRESHOLD, ...) or MALLOC_MMAP_THRESHOLD_).
void fix_heap_mmap_threshold();

}  // namespace vxp
