// zstd for the writers that compress much: a section compressed from its pieces without joining them (the
// lod_points planes of a level, hundreds of megabytes at level 13), optionally on several of zstd's own
// threads, and many small buffers (lookup pages) through one reused context.
//
// Both give one zstd frame whose header declares its content size (SPEC.md, "Codecs"). With `workers` >= 1
// the frame is zstd's multi-threaded streaming format, whose bytes do not depend on the number of workers
// (zstd promises this of streaming compression); `workers` == 0 gives the single-threaded format, which
// differs. Writers that must be deterministic across thread counts always pass at least 1.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace vxp {

// Compresses the concatenation of `pieces` into one frame at `level` on `workers` threads (0: this thread).
// Throws vxp::Error (environment) when zstd fails (out of memory).
std::vector<std::byte> zstd_compress_pieces(std::span<const std::span<const std::byte>> pieces, int level, int workers);

// One compression context reused for many small buffers: the same bytes as encode(Codec::zstd, raw, level)
// at a fraction of the cost for buffers of a few hundred bytes. Not thread-safe: one per thread.
class ZstdContext {
 public:
  ZstdContext();
  ~ZstdContext();
  ZstdContext(const ZstdContext&) = delete;
  ZstdContext& operator=(const ZstdContext&) = delete;
  std::vector<std::byte> compress(std::span<const std::byte> raw, int level);

 private:
  void* context_;
};

}  // namespace vxp
