#include "tools/lookup/lookup_builder.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <numeric>
#include <string>

#include "tools/common/interrupt.h"
#include "vxp/formats/error.h"
#include "vxp/formats/lookup_pages.h"
#include "vxp/formats/occupancy_code.h"
#include "vxp/formats/package_writer.h"
#include "vxp/formats/zstd_stream.h"

namespace vxp {

namespace {

std::string size_name(const std::array<std::uint32_t, 3>& s) {
  return std::to_string(s[0]) + "x" + std::to_string(s[1]) + "x" + std::to_string(s[2]);
}

}  // namespace

void check_lookup_options(const LookupOptions& options) {
  const auto& s = options.page_size;
  for (auto v : s)
    if (v == 0 || !std::has_single_bit(v) || v > 256)
      throw Error(ErrorKind::usage, "page size " + size_name(s) + ": each side must be a power of two up to 256");
  // A page's points must be one range of the level's Morton-ordered points (the GPU shape 32x32x16 is such a
  // page), so that the page stores only which cells are occupied.
  if (!is_morton_run_page(s))
    throw Error(ErrorKind::usage, "page size " + size_name(s) +
                                      ": must be n x n x n, 2n x n x n or 2n x 2n x n (a page must be one Morton run)");
  if (options.block_size == 0 || !std::has_single_bit(options.block_size))
    throw Error(ErrorKind::usage, "block size " + std::to_string(options.block_size) + " is not a power of two");
}

LookupLevelBuilder::LookupLevelBuilder(std::uint32_t level, const LookupOptions& options)
    : level_(level), options_(options), encoder_(0) {
  check_lookup_options(options);
  if (level > pkg::kMaxLevel)
    throw Error(ErrorKind::usage, "level " + std::to_string(level) + " is above " + std::to_string(pkg::kMaxLevel));
  const std::uint32_t grid = 1u << level;
  for (int a = 0; a < 3; ++a) {
    size_[a] = std::min(options.page_size[a], grid);
    shift_[a] = static_cast<unsigned>(std::countr_zero(size_[a]));
    page_bits_ += shift_[a];
  }
  layout_ = CoarseOccupancyLayout::of(size_, options.block_size);
  encoder_ = OccupancyEncoder(page_bits_);
  if (page_bits_ <= 16) {
    block_of_.resize(std::size_t(1) << page_bits_);
    for (std::uint64_t local = 0; local < block_of_.size(); ++local) {
      const glm::u32vec3 p = morton_decode(local);
      block_of_[local] = static_cast<std::uint16_t>(layout_.block_index(p.x, p.y, p.z));
    }
  }
}

void LookupLevelBuilder::append(std::uint64_t code) {
  if (cells_ > 0 && code <= last_)
    throw Error(ErrorKind::bad_input, "lod_points[" + std::to_string(level_) + "]: points are not in Morton order");
  const std::uint64_t run = code >> page_bits_;
  if (!open_.empty() && run != run_) close_page();
  if (open_.empty()) {
    run_ = run;
    first_ = cells_;
  }
  open_.push_back(code & ((std::uint64_t(1) << page_bits_) - 1));
  last_ = code;
  ++cells_;
}

void LookupLevelBuilder::close_page() {
  // The page coordinate from any of its cells: the cell's coordinate over the page size on each axis.
  const glm::u32vec3 cell = morton_decode(run_ << page_bits_);
  Closed c;
  c.page = {cell.x >> shift_[0], cell.y >> shift_[1], cell.z >> shift_[2]};
  c.first_point = first_;
  c.point_count = static_cast<std::uint32_t>(open_.size());
  encoder_.clear();
  c.words_offset = words_.size();
  words_.resize(words_.size() + layout_.words_per_page, 0);
  std::uint64_t* words = words_.data() + c.words_offset;
  for (const std::uint64_t local : open_) {
    encoder_.append(local);
    // In a Morton-run page the low page_bits of a cell's code are its position inside the page.
    if (!block_of_.empty()) {
      const std::uint32_t b = block_of_[local];
      words[b / 64] |= std::uint64_t(1) << (b % 64);
    } else {
      const glm::u32vec3 p = morton_decode(local);
      layout_.mark(words, p.x, p.y, p.z);
    }
  }
  c.code_offset = codes_.size();
  encoder_.write_to(codes_);
  c.code_size = codes_.size() - c.code_offset;
  closed_.push_back(c);
  open_.clear();
}

void LookupLevelBuilder::encode() {
  if (encoded_) return;
  if (!open_.empty()) close_page();
  // Each page alone, in parallel: one zstd context per thread.
  pages_.resize(closed_.size());
  tbb::enumerable_thread_specific<ZstdContext> contexts;
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, closed_.size(), 64), [&](const tbb::blocked_range<std::size_t>& range) {
        throw_if_interrupted();
        ZstdContext& context = contexts.local();
        for (std::size_t i = range.begin(); i != range.end(); ++i) {
          const Closed& c = closed_[i];
          pages_[i] = encode_lookup_page(c.page, std::span(codes_).subspan(c.code_offset, c.code_size), c.point_count,
                                         c.first_point, options_.codec, kDefaultZstdLevel, &context);
        }
      });
  std::vector<std::uint8_t>().swap(codes_);
  encoded_ = true;
}

void LookupLevelBuilder::write(PackageWriter& writer) {
  encode();
  LookupPagesBuilder builder(level_, size_, options_.codec);
  for (auto& page : pages_) builder.add_encoded_page(std::move(page));
  pages_.clear();
  builder.write(writer);
  // The directory is in Morton order of page coordinates, which for non-cubic pages is not the order of the
  // runs; the occupancy follows the directory.
  std::vector<std::size_t> order(closed_.size());
  std::iota(order.begin(), order.end(), std::size_t(0));
  auto key = [&](std::size_t i) { return morton_code(closed_[i].page[0], closed_[i].page[1], closed_[i].page[2]); };
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key(a) < key(b); });
  std::vector<std::uint64_t> words;
  words.reserve(words_.size());
  for (const std::size_t i : order)
    words.insert(words.end(), words_.begin() + static_cast<std::ptrdiff_t>(closed_[i].words_offset),
                 words_.begin() + static_cast<std::ptrdiff_t>(closed_[i].words_offset + layout_.words_per_page));
  writer.add(pkg::SectionKind::coarse_occupancy, level_, encode_coarse_occupancy(layout_, words),
             {.codec = options_.codec, .item_count = closed_.size()});
}

void write_lookup_level(PackageWriter& writer, std::uint32_t level, std::span<const PointRecord> points,
                        const LookupOptions& options) {
  LookupLevelBuilder builder(level, options);
  for (const PointRecord& p : points) builder.append(morton_code(p.x, p.y, p.z));
  builder.write(writer);
}

}  // namespace vxp
