#include "package_sections.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>

#include "tools/svo/level_sections.h"
#include "vxp/formats/package_writer.h"

namespace vxp {

namespace {

std::uint8_t srgb8_formula(float linear) {
  const float c = std::clamp(linear, 0.0f, 1.0f);
  const float s = c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
  return static_cast<std::uint8_t>(std::lround(s * 255.0f));
}

// thresholds[k - 1]: the smallest float in [0, 1] that the formula maps to k or more (it is monotonic), found by
// bisection over the bit patterns of the non-negative floats (ordered as integers).
std::array<float, 255> srgb8_thresholds() {
  std::array<float, 255> t{};
  const std::uint32_t one = std::bit_cast<std::uint32_t>(1.0f);
  for (int k = 1; k <= 255; ++k) {
    std::uint32_t lo = 0, hi = one;  // formula(lo) < k <= formula(hi)
    while (hi - lo > 1) {
      const std::uint32_t mid = lo + (hi - lo) / 2;
      (srgb8_formula(std::bit_cast<float>(mid)) >= k ? hi : lo) = mid;
    }
    t[k - 1] = std::bit_cast<float>(hi);
  }
  return t;
}

}  // namespace

std::uint8_t linear_to_srgb8(float linear) {
  static const std::array<float, 255> thresholds = srgb8_thresholds();
  if (!(linear > 0.0f)) return 0;  // negative, zero and NaN
  return static_cast<std::uint8_t>(std::upper_bound(thresholds.begin(), thresholds.end(), linear) - thresholds.begin());
}

void write_svo_nodes(PackageWriter& writer, const SparseVoxelOctree& svo, pkg::Codec codec) {
  for (std::uint32_t level = 0; level < svo.finest_level; ++level) {
    const auto& masks = svo.levels[level].child_masks;
    writer.add(pkg::SectionKind::svo_nodes, level, std::as_bytes(std::span(masks)),
               {.codec = codec, .item_count = masks.size()});
  }
}

std::vector<PointRecord> lod_point_records(const SvoLevel& level) {
  std::vector<PointRecord> records(level.codes.size());
  for (std::size_t i = 0; i < records.size(); ++i) records[i] = point_record(level.codes[i], level.cells[i]);
  return records;
}

void write_lod_points(PackageWriter& writer, const SparseVoxelOctree& svo, pkg::Codec codec, unsigned normal_bits) {
  LevelSectionsOptions options;
  options.svo_nodes = false;
  options.lookup = false;
  options.points_codec = codec;
  options.normal_bits = normal_bits;
  LevelSections sections(svo.finest_level, options);
  append_octree(sections, svo, {.normal_bits = normal_bits});
  sections.write(writer);
}

}  // namespace vxp
