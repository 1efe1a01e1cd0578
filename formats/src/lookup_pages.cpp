#include "vxp/formats/lookup_pages.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <string>

#include "vxp/formats/error.h"
#include "vxp/formats/lod_points.h"
#include "vxp/formats/occupancy_code.h"
#include "vxp/formats/package_reader.h"
#include "vxp/formats/package_writer.h"
#include "vxp/formats/zstd_stream.h"

namespace vxp {

namespace {

std::uint64_t page_key(const std::uint32_t page[3]) { return morton_code(page[0], page[1], page[2]); }

std::string page_name(const std::uint32_t page[3]) {
  return "page (" + std::to_string(page[0]) + ", " + std::to_string(page[1]) + ", " + std::to_string(page[2]) + ")";
}

unsigned page_bits(const std::uint32_t size[3]) {
  return static_cast<unsigned>(std::countr_zero(size[0]) + std::countr_zero(size[1]) + std::countr_zero(size[2]));
}

std::size_t cell_index(const std::uint32_t size[3], glm::u32vec3 c) {
  return (std::size_t(c.z) * size[1] + c.y) * size[0] + c.x;
}

}  // namespace

bool is_morton_run_page(const std::array<std::uint32_t, 3>& s) {
  for (auto v : s)
    if (v == 0 || !std::has_single_bit(v) || v > 256) return false;
  // The page's cells are one Morton run exactly when its bits are the lowest of the interleaving
  // x0 y0 z0 x1 y1 z1 ...: sides 2^a >= 2^b >= 2^c >= 2^(a-1).
  const int a = std::countr_zero(s[0]), b = std::countr_zero(s[1]), c = std::countr_zero(s[2]);
  return a >= b && b >= c && c >= a - 1;
}

LookupPagesBuilder::LookupPagesBuilder(std::uint32_t level, std::array<std::uint32_t, 3> page_size, pkg::Codec codec,
                                       int zstd_level)
    : level_(level), page_size_(page_size), codec_(codec), zstd_level_(zstd_level) {
  if (level > pkg::kMaxLevel)
    throw Error(ErrorKind::usage, "level " + std::to_string(level) + " is above " + std::to_string(pkg::kMaxLevel));
  if (!is_morton_run_page(page_size))
    throw Error(ErrorKind::usage, "page size " + std::to_string(page_size[0]) + "x" + std::to_string(page_size[1]) +
                                      "x" + std::to_string(page_size[2]) +
                                      ": sides must be powers of two up to 256 shaped n x n x n, 2n x n x n or "
                                      "2n x 2n x n (a page must be one Morton run)");
  page_bits_ = page_bits(page_size.data());
}

void LookupPagesBuilder::add_page(std::array<std::uint32_t, 3> page, std::span<const std::uint32_t> cells,
                                  std::uint64_t first_point, std::uint32_t point_count) {
  const std::size_t expected = std::size_t(page_size_[0]) * page_size_[1] * page_size_[2];
  if (cells.size() != expected)
    throw Error(ErrorKind::usage,
                "lookup page holds " + std::to_string(cells.size()) + " cells, expected " + std::to_string(expected));
  // The occupied cells in Morton order, with their ids: the ids must be the page's run of points.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> occupied;
  for (std::uint32_t z = 0; z < page_size_[2]; ++z)
    for (std::uint32_t y = 0; y < page_size_[1]; ++y)
      for (std::uint32_t x = 0; x < page_size_[0]; ++x)
        if (const std::uint32_t id = cells[cell_index(page_size_.data(), {x, y, z})]; id != kEmptyCell)
          occupied.emplace_back(morton_code(x, y, z), id);
  if (occupied.empty())
    throw Error(ErrorKind::usage, "lookup page " + page_name(page.data()) + " is empty; empty pages are not stored");
  std::sort(occupied.begin(), occupied.end());
  std::vector<std::uint64_t> codes(occupied.size());
  for (std::size_t k = 0; k < occupied.size(); ++k) {
    if (occupied[k].second != first_point + k || occupied.size() != point_count)
      throw Error(ErrorKind::usage, "lookup " + page_name(page.data()) + ": ids are not points " +
                                        std::to_string(first_point) + " .. +" + std::to_string(point_count) +
                                        " in Morton order of their cells");
    codes[k] = occupied[k].first;
  }
  add_encoded_page(encode_lookup_page(page, codes, page_bits_, first_point, codec_, zstd_level_));
}

EncodedPage encode_lookup_page(std::array<std::uint32_t, 3> page, std::span<const std::uint64_t> local_codes,
                               unsigned page_bits, std::uint64_t first_point, pkg::Codec codec, int zstd_level,
                               ZstdContext* context) {
  if (local_codes.empty())
    throw Error(ErrorKind::usage, "lookup page " + page_name(page.data()) + " is empty; empty pages are not stored");
  const auto code = encode_occupancy(local_codes, page_bits);
  return encode_lookup_page(page, code, static_cast<std::uint32_t>(local_codes.size()), first_point, codec, zstd_level,
                            context);
}

EncodedPage encode_lookup_page(std::array<std::uint32_t, 3> page, std::span<const std::uint8_t> occupancy,
                               std::uint32_t point_count, std::uint64_t first_point, pkg::Codec codec, int zstd_level,
                               ZstdContext* context) {
  if (point_count == 0)
    throw Error(ErrorKind::usage, "lookup page " + page_name(page.data()) + " is empty; empty pages are not stored");
  const auto raw = std::as_bytes(occupancy);
  // A page of a few cells does not shrink under zstd (frame header and block header); it is stored as is.
  EncodedPage out;
  pkg::Codec page_codec = codec;
  if (codec == pkg::Codec::zstd && context)
    out.stored = context->compress(raw, zstd_level);
  else
    out.stored = encode(codec, raw, zstd_level);
  if (out.stored.size() >= raw.size()) {
    out.stored.assign(raw.begin(), raw.end());
    page_codec = pkg::Codec::none;
  }
  PageEntry& e = out.entry;
  std::copy(page.begin(), page.end(), e.page);
  e.codec = static_cast<std::uint32_t>(page_codec);
  e.stored_size = static_cast<std::uint32_t>(out.stored.size());
  e.raw_size = static_cast<std::uint32_t>(raw.size());
  e.checksum = checksum(out.stored);
  e.first_point = first_point;
  e.point_count = point_count;
  return out;
}

void LookupPagesBuilder::add_encoded_page(EncodedPage page) {
  page.entry.offset = bytes_.size();
  entries_.push_back(page.entry);
  bytes_.insert(bytes_.end(), page.stored.begin(), page.stored.end());
}

void LookupPagesBuilder::write(PackageWriter& writer) {
  std::sort(entries_.begin(), entries_.end(),
            [](const PageEntry& a, const PageEntry& b) { return page_key(a.page) < page_key(b.page); });
  for (std::size_t i = 1; i < entries_.size(); ++i)
    if (page_key(entries_[i - 1].page) == page_key(entries_[i].page))
      throw Error(ErrorKind::usage, "lookup " + page_name(entries_[i].page) + " added twice");
  PageDirectoryHeader header{
      {page_size_[0], page_size_[1], page_size_[2]}, kCellFormatOccupancy, 1u << level_, 0, entries_.size()};
  std::vector<std::byte> directory(sizeof header + entries_.size() * sizeof(PageEntry));
  std::memcpy(directory.data(), &header, sizeof header);
  std::memcpy(directory.data() + sizeof header, entries_.data(), entries_.size() * sizeof(PageEntry));
  writer.add(pkg::SectionKind::page_directory, level_, directory, {.item_count = entries_.size()});
  // The pages are compressed one by one already; the section itself is stored as is.
  SectionInfo pages{pkg::SectionKind::lookup_pages,
                    level_,
                    0,
                    0,
                    bytes_.size(),
                    pkg::Codec::none,
                    pkg::kSectionRequired,
                    0,
                    entries_.size(),
                    true};
  writer.add_encoded(pages, bytes_);
}

LookupPages::LookupPages(const PackageReader& reader, std::uint32_t level) : reader_(reader), level_(level) {
  const SectionInfo* dir = reader.find(pkg::SectionKind::page_directory, level);
  if (!dir) throw_bad_input(reader.path(), "page_directory[" + std::to_string(level) + "]", "section missing");
  pages_section_ = reader.find(pkg::SectionKind::lookup_pages, level);
  if (!pages_section_) throw_bad_input(reader.path(), "lookup_pages[" + std::to_string(level) + "]", "section missing");
  const auto raw = reader.read(*dir);
  const auto fail = [&](const std::string& what) { throw_bad_input(reader.path(), dir->label(), what); };
  if (raw.size() < sizeof header_) fail("shorter than its 32-byte header");
  std::memcpy(&header_, raw.data(), sizeof header_);
  for (int a = 0; a < 3; ++a)
    if (header_.page_size[a] == 0)
      fail(std::string("page size 0 along ") + "xyz"[a] + " (" + std::to_string(header_.page_size[0]) + "x" +
           std::to_string(header_.page_size[1]) + "x" + std::to_string(header_.page_size[2]) +
           "): every edge must be a power of two");
  if (!is_morton_run_page({header_.page_size[0], header_.page_size[1], header_.page_size[2]}))
    fail("page size " + std::to_string(header_.page_size[0]) + "x" + std::to_string(header_.page_size[1]) + "x" +
         std::to_string(header_.page_size[2]) + " is not one Morton run (n x n x n, 2n x n x n or 2n x 2n x n)");
  if (header_.cell_format != kCellFormatOccupancy)
    fail("cell format " + std::to_string(header_.cell_format) + ", expected " + std::to_string(kCellFormatOccupancy) +
         " (occupancy code)");
  if (header_.reserved != 0) fail("reserved header field is " + std::to_string(header_.reserved) + ", expected 0");
  page_bits_ = page_bits(header_.page_size);
  if (level > pkg::kMaxLevel || header_.grid_cells != (1u << level))
    fail("grid of " + std::to_string(header_.grid_cells) + " cells does not match level " + std::to_string(level));
  if ((raw.size() - sizeof header_) % sizeof(PageEntry) != 0 ||
      (raw.size() - sizeof header_) / sizeof(PageEntry) != header_.page_count || header_.page_count != dir->item_count)
    fail("page count " + std::to_string(header_.page_count) + " disagrees with the section size or the TOC");
  entries_.resize(header_.page_count);
  std::memcpy(entries_.data(), raw.data() + sizeof header_, entries_.size() * sizeof(PageEntry));

  const std::uint64_t cells = std::uint64_t(header_.page_size[0]) * header_.page_size[1] * header_.page_size[2];
  keys_.reserve(entries_.size());
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    const PageEntry& e = entries_[i];
    const std::string entry = "entry " + std::to_string(i) + ", " + page_name(e.page) + ": ";
    for (int a = 0; a < 3; ++a)
      if (std::uint64_t(e.page[a]) * header_.page_size[a] >= header_.grid_cells)
        fail(entry + "outside the level's grid");
    if (e.reserved0 != 0 || e.reserved1 != 0) fail(entry + "reserved fields are not 0");
    if (e.codec > static_cast<std::uint32_t>(pkg::Codec::zstd))
      fail(entry + "unknown codec " + std::to_string(e.codec));
    if (e.offset > pages_section_->stored_size || e.stored_size > pages_section_->stored_size - e.offset)
      fail(entry + "bytes lie outside lookup_pages[" + std::to_string(level) + "]");
    if (e.raw_size == 0 && page_bits_ > 0) fail(entry + "raw size 0");
    if (e.raw_size > max_occupancy_code_bytes(cells))
      fail(entry + "raw size " + std::to_string(e.raw_size) + " is more than an occupancy code of " +
           std::to_string(cells) + " cells takes");
    if (e.point_count == 0 || e.point_count > cells)
      fail(entry + "point count " + std::to_string(e.point_count) + " out of range");
    // Ids are u32 and kEmptyCell is reserved.
    if (e.first_point >= kEmptyCell || e.point_count > kEmptyCell - e.first_point)
      fail(entry + "points " + std::to_string(e.first_point) + " .. +" + std::to_string(e.point_count) +
           " do not fit 32-bit ids");
    keys_.push_back(page_key(e.page));
    if (i > 0 && keys_[i] <= keys_[i - 1]) fail(entry + "not in Morton order (or repeated)");
  }
  if (pages_section_->item_count != entries_.size())
    fail("lists " + std::to_string(entries_.size()) + " pages, lookup_pages[" + std::to_string(level) + "] holds " +
         std::to_string(pages_section_->item_count));
  // Pages may not share bytes.
  std::vector<std::pair<std::uint64_t, std::uint64_t>> ranges;
  ranges.reserve(entries_.size());
  for (const auto& e : entries_) ranges.emplace_back(e.offset, e.stored_size);
  std::sort(ranges.begin(), ranges.end());
  for (std::size_t i = 1; i < ranges.size(); ++i)
    if (ranges[i - 1].first + ranges[i - 1].second > ranges[i].first) fail("two pages share bytes");
}

const PageEntry* LookupPages::find(std::array<std::uint32_t, 3> page) const {
  // Outside the grid there is no page (and Morton codes keep only 21 bits per axis, so such a coordinate
  // could alias a page inside it).
  for (int a = 0; a < 3; ++a)
    if (page[a] >= (header_.grid_cells + header_.page_size[a] - 1) / header_.page_size[a]) return nullptr;
  const std::uint64_t key = page_key(page.data());
  auto it = std::lower_bound(keys_.begin(), keys_.end(), key);
  if (it == keys_.end() || *it != key) return nullptr;
  return &entries_[static_cast<std::size_t>(it - keys_.begin())];
}

std::vector<std::uint64_t> LookupPages::read_page_codes(const PageEntry& e) const {
  const std::string where = reader_.where(*pages_section_) + ": " + page_name(e.page);
  auto stored = reader_.stored_range(*pages_section_, e.offset, e.stored_size);
  if (checksum(stored) != e.checksum) throw Error(ErrorKind::bad_input, where + ": checksum mismatch (corrupted)");
  const auto raw = decode(static_cast<pkg::Codec>(e.codec), stored, e.raw_size, where);
  return decode_occupancy({reinterpret_cast<const std::uint8_t*>(raw.data()), raw.size()}, page_bits_, e.point_count,
                          where);
}

std::vector<std::uint32_t> LookupPages::read_page(const PageEntry& e) const {
  const auto codes = read_page_codes(e);
  std::vector<std::uint32_t> cells(std::size_t(header_.page_size[0]) * header_.page_size[1] * header_.page_size[2],
                                   kEmptyCell);
  // The k-th occupied cell in Morton order holds the k-th point of the page's run.
  for (std::size_t k = 0; k < codes.size(); ++k)
    cells[cell_index(header_.page_size, morton_decode(codes[k]))] = static_cast<std::uint32_t>(e.first_point + k);
  return cells;
}

}  // namespace vxp
