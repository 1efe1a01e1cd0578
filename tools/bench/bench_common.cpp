#include "tools/bench/bench_common.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <ctime>
#include <fstream>
#include <thread>

#include "vxp/runtime/level_streamer.h"
#include "vxp/runtime/renderer.h"

namespace vxp {

namespace {

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown";
}

std::string gl_string(GLenum name) {
  const auto* text = reinterpret_cast<const char*>(glGetString(name));
  return text ? text : "";
}

}  // namespace

nlohmann::json spread(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  const double median = n == 0 ? 0 : n % 2 ? values[n / 2] : (values[n / 2 - 1] + values[n / 2]) / 2;
  return {{"median", median}, {"min", n ? values.front() : 0.0}, {"max", n ? values.back() : 0.0}};
}

std::string today() {
  const std::time_t now = std::time(nullptr);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%d", std::gmtime(&now));
  return text;
}

nlohmann::json machine_json() {
  return {{"cpu", cpu_model()},
          {"hardware_threads", std::thread::hardware_concurrency()},
          {"gl_vendor", gl_string(GL_VENDOR)},
          {"gl_renderer", gl_string(GL_RENDERER)},
          {"gl_version", gl_string(GL_VERSION)}};
}

nlohmann::json streaming_json(const StreamingStats& s) {
  return {{"budget_bytes", s.budget_bytes},
          {"resident_bytes", s.resident_bytes},
          {"requested", s.requested},
          {"uploaded", s.uploaded},
          {"evicted", s.evicted},
          {"pages_requested", s.pages_requested},
          {"pages_uploaded", s.pages_uploaded},
          {"pages_evicted", s.pages_evicted},
          {"pages_resident", s.pages_resident},
          {"bytes_uploaded", s.bytes_uploaded},
          {"pending", s.pending},
          {"pending_in_view", s.pending_in_view},
          {"instances_standing_in", s.instances_standing_in}};
}

nlohmann::json frame_stats_json(const FrameStats& stats) {
  nlohmann::json passes = nlohmann::json::object();
  for (const auto& [name, ms] : stats.gpu_ms) passes[name] = ms;
  nlohmann::json per_level = nlohmann::json::object();
  for (const auto& [level, count] : stats.instances_per_level) per_level[std::to_string(level)] = count;
  return {{"level", stats.level},
          {"gpu_ms", passes},
          {"gpu_total_ms", stats.gpu_total_ms},
          {"cpu_ms", stats.cpu_ms},
          {"instances_culled", stats.instances_culled},
          {"instances_skipped", stats.instances_skipped},
          {"instances_drawn", stats.instances_drawn},
          {"instances_occluded", stats.instances_occluded},
          {"instances_box_proxy", stats.instances_box_proxy},
          {"instances_per_level", per_level},
          {"filter_pixels", stats.filter_pixels},
          {"batch_layers", stats.batch_layers},
          {"batch_groups", stats.batch_groups},
          {"slots_filled", stats.slots_filled},
          {"marched_pixels", stats.marched_pixels},
          {"mean_steps", stats.mean_steps},
          {"max_steps", stats.max_steps},
          {"billboards", stats.billboards},
          {"pages_resident", stats.pages_resident},
          {"gpu_bytes", stats.gpu_bytes},
          {"streaming", stats.streaming ? streaming_json(stats.stream) : nlohmann::json(nullptr)}};
}

}  // namespace vxp
