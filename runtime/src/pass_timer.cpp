#include "pass_timer.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <chrono>

namespace vxp {

namespace {
double steady_ms() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

PassTimer::~PassTimer() {
  for (const Pass& pass : passes_)
    if (pass.start) free_queries_.insert(free_queries_.end(), {pass.start, pass.end});
  if (!free_queries_.empty()) glDeleteQueries(static_cast<GLsizei>(free_queries_.size()), free_queries_.data());
}

void PassTimer::begin_frame(bool enabled, bool finish) {
  enabled_ = enabled;
  finish_ = finish;
}

void PassTimer::begin(const char* name) {
  if (!enabled_) return;
  if (finish_) {
    glFinish();
    passes_.push_back({name, 0, 0});
    started_ms_ = steady_ms();
    return;
  }
  while (free_queries_.size() < 2) {
    GLuint query = 0;
    glCreateQueries(GL_TIMESTAMP, 1, &query);
    free_queries_.push_back(query);
  }
  const GLuint start = free_queries_.back();
  free_queries_.pop_back();
  const GLuint end = free_queries_.back();
  free_queries_.pop_back();
  passes_.push_back({name, start, end});
  glQueryCounter(start, GL_TIMESTAMP);
}

void PassTimer::end() {
  if (!enabled_) return;
  if (finish_) {
    glFinish();
    passes_.back().cpu_ms = steady_ms() - started_ms_;
    return;
  }
  glQueryCounter(passes_.back().end, GL_TIMESTAMP);
}

void PassTimer::collect(FrameStats& stats) {
  for (const Pass& pass : passes_) {
    double ms = pass.cpu_ms;
    if (pass.start) {
      GLuint64 start = 0, end = 0;
      glGetQueryObjectui64v(pass.start, GL_QUERY_RESULT, &start);
      glGetQueryObjectui64v(pass.end, GL_QUERY_RESULT, &end);
      ms = end > start ? (end - start) / 1e6 : 0.0;
      free_queries_.push_back(pass.start);
      free_queries_.push_back(pass.end);
    }
    auto same = std::find_if(stats.gpu_ms.begin(), stats.gpu_ms.end(),
                             [&](const auto& timed) { return timed.first == pass.name; });
    if (same == stats.gpu_ms.end())
      stats.gpu_ms.emplace_back(pass.name, ms);
    else
      same->second += ms;
    stats.gpu_total_ms += ms;
  }
  passes_.clear();
}

}  // namespace vxp
