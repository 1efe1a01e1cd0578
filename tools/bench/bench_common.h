// What every vxp bench report shares: medians and spreads, the date, the machine it ran on, and a frame's
// statistics and streaming counters (which `vxp render --stats --json` reports the same way).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace vxp {

// {"median", "min", "max"} of `values` (zeros when empty).
nlohmann::json spread(std::vector<double> values);
std::string today();  // YYYY-MM-DD, UTC
// CPU model, hardware threads and the GL vendor, renderer and version (needs a current context).
nlohmann::json machine_json();

struct StreamingStats;
struct FrameStats;
// Every counter of `stats` under its field's name.
nlohmann::json streaming_json(const StreamingStats& stats);
// Every field of a frame's statistics under its name (vxp render --stats --json, vxp bench): passes' times in
// "gpu_ms", levels as string keys, the streaming counters or null.
nlohmann::json frame_stats_json(const FrameStats& stats);

}  // namespace vxp
