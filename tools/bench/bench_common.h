// What every vxp bench report shares: medians and spreads, the date, and the machine it ran on.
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

}  // namespace vxp
