#include "package_sections.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <string>

#include "vxp/formats/error.h"
#include "vxp/formats/lookup_pages.h"
#include "vxp/formats/package_writer.h"

namespace vxp {

namespace {

std::string size_name(const std::array<std::uint32_t, 3>& s) {
  return std::to_string(s[0]) + "x" + std::to_string(s[1]) + "x" + std::to_string(s[2]);
}

// A page's points must be one range of the level's Morton-ordered points (the GPU shape 32x32x16 is such
// a page), so that the page stores only which cells are occupied.
void check_page_shape(const std::array<std::uint32_t, 3>& s) {
  for (auto v : s)
    if (v == 0 || !std::has_single_bit(v) || v > 256)
      throw Error(ErrorKind::usage, "page size " + size_name(s) + ": each side must be a power of two up to 256");
  if (!is_morton_run_page(s))
    throw Error(ErrorKind::usage, "page size " + size_name(s) +
                                      ": must be n x n x n, 2n x n x n or 2n x 2n x n (a page must be one Morton run)");
}

}  // namespace

std::uint8_t linear_to_srgb8(float linear) {
  const float c = std::clamp(linear, 0.0f, 1.0f);
  const float s = c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
  return static_cast<std::uint8_t>(std::lround(s * 255.0f));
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
  for (std::size_t i = 0; i < records.size(); ++i) {
    const SvoCell& cell = level.cells[i];
    Point p;
    p.cell = glm::u16vec3(morton_decode(level.codes[i]));
    p.normal = cell.normal();
    p.uv = cell.uv;
    const glm::vec3 albedo = cell.albedo();
    p.srgba = {linear_to_srgb8(albedo.r), linear_to_srgb8(albedo.g), linear_to_srgb8(albedo.b), 255};
    p.material = cell.material;
    records[i] = encode_point(p);
  }
  return records;
}

void write_lod_points(PackageWriter& writer, const SparseVoxelOctree& svo, pkg::Codec codec, unsigned normal_bits) {
  for (std::uint32_t level = 0; level <= svo.finest_level; ++level) {
    const auto records = lod_point_records(svo.levels[level]);
    writer.add(pkg::SectionKind::lod_points, level, encode_lod_points(records, level, normal_bits),
               {.codec = codec, .item_count = records.size()});
  }
}

void write_lookup_level(PackageWriter& writer, std::uint32_t level, std::span<const PointRecord> points,
                        const LookupOptions& options) {
  const std::uint32_t grid = 1u << level;
  // A page never exceeds the level's grid: coarse levels get one page of the whole grid.
  std::array<std::uint32_t, 3> size = options.page_size;
  check_page_shape(size);
  for (auto& s : size) s = std::min(s, grid);
  const std::uint32_t block = options.block_size;
  if (block == 0 || !std::has_single_bit(block))
    throw Error(ErrorKind::usage, "block size " + std::to_string(block) + " is not a power of two");
  std::array<std::uint32_t, 3> blocks{};
  for (int a = 0; a < 3; ++a) blocks[a] = std::max(1u, size[a] / block);
  const std::uint32_t block_bits = blocks[0] * blocks[1] * blocks[2];
  const std::uint32_t words_per_page = (block_bits + 63) / 64;

  LookupPagesBuilder builder(level, size, options.codec);
  std::vector<std::uint32_t> cells(std::size_t(size[0]) * size[1] * size[2], kEmptyCell);
  // A page is one run of the cells' Morton order (check_page_shape), so the points of a page are one run
  // of the points: the run's key is the cell code without its in-page bits.
  const int page_bits = std::countr_zero(size[0]) + std::countr_zero(size[1]) + std::countr_zero(size[2]);
  std::vector<std::pair<std::uint64_t, std::vector<std::uint64_t>>> occupancy;  // page Morton code, words
  std::size_t i = 0;
  std::uint64_t previous_run = 0;
  while (i < points.size()) {
    const std::uint64_t run = morton_code(points[i].x, points[i].y, points[i].z) >> page_bits;
    if (i > 0 && run <= previous_run)
      throw Error(ErrorKind::bad_input, "lod_points[" + std::to_string(level) + "]: points are not in Morton order");
    previous_run = run;
    const std::array<std::uint32_t, 3> page = {points[i].x / size[0], points[i].y / size[1], points[i].z / size[2]};
    const std::size_t first = i;
    std::vector<std::uint64_t> words(words_per_page, 0);
    for (; i < points.size() && (morton_code(points[i].x, points[i].y, points[i].z) >> page_bits) == run; ++i) {
      const std::uint32_t x = points[i].x % size[0], y = points[i].y % size[1], z = points[i].z % size[2];
      cells[(std::size_t(z) * size[1] + y) * size[0] + x] = static_cast<std::uint32_t>(i);
      const std::uint32_t b = ((z / block) * blocks[1] + y / block) * blocks[0] + x / block;
      words[b / 64] |= 1ull << (b % 64);
    }
    builder.add_page(page, cells, first, static_cast<std::uint32_t>(i - first));
    occupancy.emplace_back(morton_code(page[0], page[1], page[2]), std::move(words));
    for (std::size_t j = first; j < i; ++j) {
      const std::uint32_t x = points[j].x % size[0], y = points[j].y % size[1], z = points[j].z % size[2];
      cells[(std::size_t(z) * size[1] + y) * size[0] + x] = kEmptyCell;
    }
  }
  builder.write(writer);
  // The directory is in Morton order of page coordinates, which for non-cubic pages is not the order of the
  // runs; the occupancy follows the directory.
  std::sort(occupancy.begin(), occupancy.end());

  // coarse_occupancy: u32 block_size, u32 words_per_page, u64 page_count, then the words (SPEC.md).
  const std::uint64_t count = occupancy.size();
  std::vector<std::byte> raw(16 + count * words_per_page * 8);
  const std::uint32_t head[2] = {block, words_per_page};
  std::memcpy(raw.data(), head, 8);
  std::memcpy(raw.data() + 8, &count, 8);
  for (std::size_t p = 0; p < count; ++p)
    std::memcpy(raw.data() + 16 + p * words_per_page * 8, occupancy[p].second.data(), words_per_page * 8);
  writer.add(pkg::SectionKind::coarse_occupancy, level, raw, {.codec = options.codec, .item_count = count});
}

}  // namespace vxp
