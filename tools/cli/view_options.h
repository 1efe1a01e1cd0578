// The command line's spellings of what the runtime takes as values: image sizes, orbit cameras, render modes and
// lookup back ends. The runtime's own errors name the value; these name the option it came from.
#pragma once

#include <string>
#include <utility>

#include "vxp/runtime/camera.h"
#include "vxp/runtime/gpu_lookup_table.h"
#include "vxp/runtime/renderer.h"

namespace vxp::cli {

// "WxH", each side 1..kMaxImageSize. Throws vxp::Error (usage) naming `option` and the text.
std::pair<int, int> parse_image_size(const std::string& option, const std::string& text);

// "orbit:YAW,PITCH[,DIST]" (degrees, bounding radii) around `around` (orbit_camera). Throws vxp::Error (usage)
// naming `option` and the text.
Camera parse_orbit(const std::string& option, const std::string& text, const Sphere& around, double fov_y_degrees);

// parse_render_mode and parse_lookup_backend, their errors prefixed with `option`.
RenderMode parse_mode(const std::string& option, const std::string& text);
LookupBackend parse_lookup(const std::string& option, const std::string& text);

}  // namespace vxp::cli
