#include "view_options.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "vxp/formats/error.h"

namespace vxp::cli {

namespace {
// `parse(text)`, a usage error of it named after `option`.
template <typename Parse>
auto named(const std::string& option, Parse parse) {
  try {
    return parse();
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::usage) throw;
    throw Error(ErrorKind::usage, option + ": " + e.what());
  }
}
}  // namespace

std::pair<int, int> parse_image_size(const std::string& option, const std::string& text) {
  const auto x = text.find('x');
  const std::string expected = "': expected WxH with each 1.." + std::to_string(kMaxImageSize) + ", e.g. 1280x720";
  if (x == std::string::npos) throw Error(ErrorKind::usage, option + " '" + text + expected);
  char* end = nullptr;
  const long width = std::strtol(text.c_str(), &end, 10);
  const bool width_ok = x > 0 && end == text.c_str() + x;
  const long height = std::strtol(text.c_str() + x + 1, &end, 10);
  if (!width_ok || x + 1 == text.size() || *end != '\0' || width < 1 || height < 1 || width > kMaxImageSize ||
      height > kMaxImageSize)
    throw Error(ErrorKind::usage, option + " '" + text + expected);
  return {static_cast<int>(width), static_cast<int>(height)};
}

Camera parse_orbit(const std::string& option, const std::string& text, const Sphere& around, double fov_y_degrees) {
  const std::string prefix = "orbit:";
  const std::string named = option + " '" + text + "'";
  if (text.rfind(prefix, 0) != 0) throw Error(ErrorKind::usage, named + ": expected orbit:YAW,PITCH[,DIST]");
  std::vector<double> values;
  std::size_t at = prefix.size();
  while (at <= text.size()) {
    const std::size_t comma = std::min(text.find(',', at), text.size());
    const std::string field = text.substr(at, comma - at);
    char* end = nullptr;
    const double value = std::strtod(field.c_str(), &end);
    if (field.empty() || *end != '\0' || !std::isfinite(value))
      throw Error(ErrorKind::usage, named + ": '" + field + "' is not a number");
    values.push_back(value);
    at = comma + 1;
  }
  if (values.size() < 2 || values.size() > 3)
    throw Error(ErrorKind::usage, named + ": expected orbit:YAW,PITCH[,DIST]");
  if (values.size() == 3 && values[2] <= 0)
    throw Error(ErrorKind::usage, named + ": DIST must be positive (bounding radii)");
  return orbit_camera(around, values[0], values[1], values.size() == 3 ? values[2] : 0, fov_y_degrees);
}

RenderMode parse_mode(const std::string& option, const std::string& text) {
  return named(option, [&] { return parse_render_mode(text); });
}

LookupBackend parse_lookup(const std::string& option, const std::string& text) {
  return named(option, [&] { return parse_lookup_backend(text); });
}

}  // namespace vxp::cli
