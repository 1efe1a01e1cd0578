// What every vxp bench report shares: medians and spreads, the date, the machine it ran on, and the streaming
// counters of a frame (which `vxp render --stats --json` reports the same way).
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
// Every counter of `stats` under its field's name.
nlohmann::json streaming_json(const StreamingStats& stats);

}  // namespace vxp
