// CPU time per stage, summed over the threads that worked on it (each thread's own CPU clock), for the
// per-stage table of `vxp convert`: the stages of a streamed conversion overlap in time, so wall-clock spans
// cannot tell them apart, and a busy machine inflates wall time but not CPU time.
#pragma once

#include <sys/resource.h>
#include <time.h>

#include <mutex>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace vxp {

class StageClock {
 public:
  // This thread's CPU time in seconds.
  static double thread_cpu_seconds() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
  }

  // This process's CPU time in seconds, every thread (zstd's own threads too).
  static double process_cpu_seconds() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return double(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
           1e-6 * double(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  }

  void add(std::string_view stage, double cpu_seconds) {
    std::lock_guard lock(mutex_);
    for (auto& [name, total] : totals_)
      if (name == stage) {
        total += cpu_seconds;
        return;
      }
    totals_.emplace_back(std::string(stage), cpu_seconds);
  }

  // Adds this thread's CPU time between construction and destruction to `stage` (a name that outlives the
  // scope, such as a literal); a null clock measures nothing.
  class Scope {
   public:
    Scope(StageClock* clock, std::string_view stage)
        : clock_(clock), stage_(stage), start_(clock ? thread_cpu_seconds() : 0) {}
    ~Scope() {
      if (clock_) clock_->add(stage_, thread_cpu_seconds() - start_);
    }
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

   private:
    StageClock* clock_;
    std::string_view stage_;
    double start_;
  };

  // Adds the whole process's CPU time between construction and destruction to `stage`: for work that runs on
  // threads of its own (zstd's) while nothing else does.
  class ProcessScope {
   public:
    ProcessScope(StageClock* clock, std::string_view stage)
        : clock_(clock), stage_(stage), start_(clock ? process_cpu_seconds() : 0) {}
    ~ProcessScope() {
      if (clock_) clock_->add(stage_, process_cpu_seconds() - start_);
    }
    ProcessScope(const ProcessScope&) = delete;
    ProcessScope& operator=(const ProcessScope&) = delete;

   private:
    StageClock* clock_;
    std::string_view stage_;
    double start_;
  };

  // Stages in the order they were first measured, with their CPU seconds.
  std::vector<std::pair<std::string, double>> totals() const {
    std::lock_guard lock(mutex_);
    return totals_;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<std::pair<std::string, double>> totals_;
};

}  // namespace vxp
