// Error of a rendered frame against a reference frame of the same camera (normally the `mesh` mode of the
// source triangles): what `vxp render --reference --compare`, `vxp bench` and the render tests report.
#pragma once

#include <cstdint>

#include <nlohmann/json.hpp>

#include "vxp/runtime/renderer.h"

namespace vxp {

struct FrameComparison {
  std::uint64_t reference_pixels = 0;  // covered in the reference
  std::uint64_t test_pixels = 0;       // covered in the frame
  double silhouette_iou = 0;           // |both covered| / |either covered|
  // Reference pixels away from the silhouette (their 3x3 neighbourhood is covered in the reference) that the
  // frame leaves uncovered, as a fraction of such pixels: holes, not edge aliasing.
  double hole_fraction = 0;
  std::uint64_t interior_pixels = 0;
  // Over interior pixels covered in both: |depth - reference depth| in cells of the drawn level, and the
  // angle between the normals, degrees.
  double depth_error_mean = 0, depth_error_rms = 0, depth_error_p95 = 0, depth_error_max = 0;
  double normal_error_mean = 0, normal_error_p95 = 0;
  double colour_psnr = 0;  // dB over pixels covered in either, RGB of the shaded image
  // dB over the interior pixels (above) that the frame covers: the shading's error without the silhouette's
  // aliasing, which dominates colour_psnr on a small object (a pixel covered by one side only is off by its colour).
  double interior_colour_psnr = 0;
  std::uint64_t non_finite_values = 0;  // NaN or Inf anywhere in the frame's depth, normal or albedo
};

// `cell_size` is the world size of a cell of the drawn level (depth errors are reported in cells). Throws
// vxp::Error (usage) when the frames differ in size.
FrameComparison compare_frames(const FrameImages& frame, const FrameImages& reference, double cell_size);
nlohmann::json to_json(const FrameComparison& comparison);

}  // namespace vxp
