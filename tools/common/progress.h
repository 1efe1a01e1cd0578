// Progress of long work, drawn as a bar on stderr. The same object is the stages' cancellation hook
// (as OpenVDB's interrupters are): a stage calls advance() and may stop when cancelled() says so.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

#include "tools/common/interrupt.h"

namespace vxp {

class Progress {
 public:
  // `enabled` false (--quiet, or stderr not a terminal) draws nothing; counting still works.
  Progress(std::string label, std::uint64_t total, bool enabled);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // Thread-safe; redraws at most every 100 ms.
  void advance(std::uint64_t amount = 1);
  void finish();
  std::uint64_t done() const { return done_.load(std::memory_order_relaxed); }
  // True once Ctrl-C (SIGINT) or SIGTERM arrived inside an InterruptScope (tools/common/interrupt.h).
  bool cancelled() const { return interrupt_requested(); }

  // A progress that draws nothing, for library callers and tests that do not want one.
  static Progress& silent();
  // True when stderr is a terminal: the default for `enabled` when not --quiet.
  static bool stderr_is_terminal();

 private:
  void draw(bool final);

  std::string label_;
  std::uint64_t total_;
  bool enabled_;
  bool finished_ = false;
  std::atomic<std::uint64_t> done_{0};
  std::atomic<std::int64_t> next_draw_ns_{0};
  std::chrono::steady_clock::time_point start_;
  std::mutex draw_mutex_;
};

}  // namespace vxp
