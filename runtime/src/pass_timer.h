// GPU time per pass (FrameStats::gpu_ms), with GL_TIMESTAMP query pairs, or, settings.finish_timed_passes, with
// the CPU clock between two glFinish (llvmpipe runs a draw when its scene is flushed, not where a query sits, so
// its timestamps do not split a frame into passes; finishing does, at the cost of the overlap it takes away).
// Timestamp pairs rather than GL_TIME_ELAPSED: llvmpipe answers TIME_ELAPSED queries around passes without draws
// with a raw timestamp. Does nothing unless settings.stats.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "vxp/runtime/renderer.h"

namespace vxp {

class PassTimer {
 public:
  PassTimer() = default;
  ~PassTimer();
  PassTimer(const PassTimer&) = delete;
  PassTimer& operator=(const PassTimer&) = delete;

  // Whether and how this frame's passes are timed (settings.stats, settings.finish_timed_passes).
  void begin_frame(bool enabled, bool finish);
  void begin(const char* name);
  void end();
  // After the frame's glFinish: the passes' times into stats.gpu_ms (passes of the same name summed, in the order
  // they first ran) and stats.gpu_total_ms.
  void collect(FrameStats& stats);

 private:
  struct Pass {
    std::string name;
    unsigned start, end;  // queries (0 when finish-timed)
    double cpu_ms = 0;    // finish-timed: from glFinish before to glFinish after the pass
  };
  bool enabled_ = false, finish_ = false;
  double started_ms_ = 0;
  std::vector<Pass> passes_;
  std::vector<unsigned> free_queries_;
};

}  // namespace vxp
