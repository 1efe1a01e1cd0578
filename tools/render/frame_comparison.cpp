#include "frame_comparison.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "vxp/formats/error.h"

namespace vxp {

namespace {

double percentile(std::vector<double>& values, double p) {
  if (values.empty()) return 0;
  const std::size_t k = std::min(values.size() - 1, static_cast<std::size_t>(p * (values.size() - 1) + 0.5));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

double mean(const std::vector<double>& values) {
  double sum = 0;
  for (double v : values) sum += v;
  return values.empty() ? 0 : sum / values.size();
}

}  // namespace

FrameComparison compare_frames(const FrameImages& frame, const FrameImages& reference, double cell_size) {
  if (frame.width != reference.width || frame.height != reference.height)
    throw Error(ErrorKind::usage, "compare_frames: the frame and the reference differ in size");
  FrameComparison c;
  const int w = frame.width, h = frame.height;
  auto covered = [](const FrameImages& f, int x, int y) {
    return x >= 0 && y >= 0 && x < f.width && y < f.height && f.coverage[std::size_t(y) * f.width + x] != 0;
  };
  std::uint64_t both = 0, either = 0, holes = 0;
  std::vector<double> depth_errors, normal_errors;
  double squared_error = 0, interior_squared_error = 0;
  std::uint64_t colour_samples = 0, interior_colour_samples = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t i = std::size_t(y) * w + x;
      for (int k = 0; k < 3; ++k)
        c.non_finite_values += !std::isfinite(frame.normal[3 * i + k]) + !std::isfinite(frame.albedo[3 * i + k]);
      c.non_finite_values += !std::isfinite(frame.depth[i]);
      const bool in_frame = frame.coverage[i] != 0, in_reference = reference.coverage[i] != 0;
      c.test_pixels += in_frame;
      c.reference_pixels += in_reference;
      both += in_frame && in_reference;
      either += in_frame || in_reference;
      if (in_frame || in_reference) {
        for (int k = 0; k < 3; ++k) {
          const double d = (frame.colour[4 * i + k] - reference.colour[4 * i + k]) / 255.0;
          squared_error += d * d;
        }
        colour_samples += 3;
      }
      bool interior = in_reference;
      for (int dy = -1; dy <= 1 && interior; ++dy)
        for (int dx = -1; dx <= 1 && interior; ++dx) interior = covered(reference, x + dx, y + dy);
      if (!interior) continue;
      ++c.interior_pixels;
      if (!in_frame) {
        ++holes;
        continue;
      }
      for (int k = 0; k < 3; ++k) {
        const double d = (frame.colour[4 * i + k] - reference.colour[4 * i + k]) / 255.0;
        interior_squared_error += d * d;
      }
      interior_colour_samples += 3;
      depth_errors.push_back(std::abs(double(frame.depth[i]) - reference.depth[i]) / cell_size);
      double dot = 0;
      for (int k = 0; k < 3; ++k) dot += double(frame.normal[3 * i + k]) * reference.normal[3 * i + k];
      normal_errors.push_back(std::acos(std::clamp(dot, -1.0, 1.0)) * 180 / M_PI);
    }
  }
  c.silhouette_iou = either ? double(both) / either : 1.0;
  c.hole_fraction = c.interior_pixels ? double(holes) / c.interior_pixels : 0.0;
  c.depth_error_mean = mean(depth_errors);
  double squares = 0;
  for (double e : depth_errors) squares += e * e;
  c.depth_error_rms = depth_errors.empty() ? 0 : std::sqrt(squares / depth_errors.size());
  c.depth_error_max = depth_errors.empty() ? 0 : *std::max_element(depth_errors.begin(), depth_errors.end());
  c.depth_error_p95 = percentile(depth_errors, 0.95);
  c.normal_error_mean = mean(normal_errors);
  c.normal_error_p95 = percentile(normal_errors, 0.95);
  const double mse = colour_samples ? squared_error / colour_samples : 0;
  c.colour_psnr = mse > 0 ? 10 * std::log10(1 / mse) : INFINITY;
  const double interior_mse = interior_colour_samples ? interior_squared_error / interior_colour_samples : 0;
  c.interior_colour_psnr = interior_mse > 0 ? 10 * std::log10(1 / interior_mse) : INFINITY;
  return c;
}

nlohmann::json to_json(const FrameComparison& c) {
  return {{"reference_pixels", c.reference_pixels},
          {"test_pixels", c.test_pixels},
          {"silhouette_iou", c.silhouette_iou},
          {"hole_fraction", c.hole_fraction},
          {"interior_pixels", c.interior_pixels},
          {"depth_error_cells",
           {{"mean", c.depth_error_mean},
            {"rms", c.depth_error_rms},
            {"p95", c.depth_error_p95},
            {"max", c.depth_error_max}}},
          {"normal_error_degrees", {{"mean", c.normal_error_mean}, {"p95", c.normal_error_p95}}},
          {"colour_psnr_db", std::isfinite(c.colour_psnr) ? nlohmann::json(c.colour_psnr) : nlohmann::json("inf")},
          {"interior_colour_psnr_db",
           std::isfinite(c.interior_colour_psnr) ? nlohmann::json(c.interior_colour_psnr) : nlohmann::json("inf")},
          {"non_finite_values", c.non_finite_values}};
}

}  // namespace vxp
