// formats/SPEC.md checked against the code, so that the page and the writer cannot drift apart: the example
// package of the page's appendix, written here with the real writer, must be byte for byte the annotated hex dump
// printed there, and the worked values the page lists for its formulas (Morton codes, octahedral normals, normals
// at rest) must be what the code computes. The page is parsed at test time: every table and the dump follow a
// marker line `<!-- spec-test: NAME -->`. On a mismatch the test prints the dump the writer makes, to paste.
#include <gtest/gtest.h>

#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "test_support.h"
#include "vxp/formats/coarse_occupancy.h"
#include "vxp/formats/codec.h"
#include "vxp/formats/lod_points.h"
#include "vxp/formats/lod_points_codec.h"
#include "vxp/formats/lookup_pages.h"
#include "vxp/formats/metadata.h"
#include "vxp/formats/occupancy_code.h"
#include "vxp/formats/package_reader.h"
#include "vxp/formats/package_writer.h"
#include "vxp/formats/proxy_mesh.h"
#include "vxp/formats/surface_offsets.h"

using namespace vxp;

namespace {

// SPEC.md in the source tree: from VXP_SOURCE_DIR where the build defines it, else from this file's path (absolute
// unless ccache rewrote it), else from the folders above the test binary and the working folder (a build folder
// inside the source tree).
std::filesystem::path spec_path() {
  std::vector<std::filesystem::path> candidates;
#ifdef VXP_SOURCE_DIR
  candidates.push_back(std::filesystem::path(VXP_SOURCE_DIR) / "formats/SPEC.md");
#endif
  if (std::filesystem::path here(__FILE__); here.is_absolute())
    candidates.push_back(here.parent_path().parent_path().parent_path() / "formats/SPEC.md");
  std::error_code ec;
  for (auto start : {std::filesystem::read_symlink("/proc/self/exe", ec), std::filesystem::current_path(ec)})
    for (auto dir = start; !dir.empty() && dir != dir.parent_path(); dir = dir.parent_path())
      candidates.push_back(dir / "formats/SPEC.md");
  for (const auto& c : candidates)
    if (std::filesystem::is_regular_file(c, ec)) return c;
  return {};
}

std::vector<std::string> spec_lines() {
  const auto path = spec_path();
  if (path.empty()) {
    ADD_FAILURE() << "formats/SPEC.md not found above the test binary or the working folder";
    return {};
  }
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// The lines after the marker `<!-- spec-test: NAME -->`: the rows of the table that follows it (cells trimmed,
// header and separator rows dropped), or the lines of the fenced block that follows it.
std::vector<std::string> block_after(const std::vector<std::string>& lines, const std::string& name) {
  const std::string marker = "<!-- spec-test: " + name + " -->";
  std::size_t i = 0;
  while (i < lines.size() && lines[i].find(marker) == std::string::npos) ++i;
  std::vector<std::string> out;
  if (i == lines.size()) {
    ADD_FAILURE() << "SPEC.md has no marker " << marker;
    return out;
  }
  ++i;
  while (i < lines.size() && lines[i].empty()) ++i;
  if (i < lines.size() && lines[i].rfind("```", 0) == 0) {
    for (++i; i < lines.size() && lines[i].rfind("```", 0) != 0; ++i) out.push_back(lines[i]);
    return out;
  }
  for (std::size_t row = 0; i < lines.size() && lines[i].rfind("|", 0) == 0; ++i, ++row)
    if (row >= 2) out.push_back(lines[i]);
  return out;
}

std::vector<std::string> cells_of(const std::string& row) {
  std::vector<std::string> cells;
  std::stringstream s(row.substr(1));
  for (std::string cell; std::getline(s, cell, '|');) {
    const auto b = cell.find_first_not_of(" `"), e = cell.find_last_not_of(" `");
    cells.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
  }
  return cells;
}

// The rows of the table after marker NAME, each split into cells: at least four rows (a table of worked values that
// lost its rows checks nothing), each of at least `columns` cells (shorter rows fail and are dropped).
struct Row {
  std::string text;
  std::vector<std::string> cells;
};
std::vector<Row> table(const std::string& name, std::size_t columns) {
  std::vector<Row> rows;
  for (const auto& line : block_after(spec_lines(), name)) {
    Row row{line, cells_of(line)};
    if (row.cells.size() < columns)
      ADD_FAILURE() << "SPEC.md table " << name << ": row '" << line << "' has fewer than " << columns << " cells";
    else
      rows.push_back(std::move(row));
  }
  EXPECT_GE(rows.size(), 4u) << "SPEC.md table " << name;
  return rows;
}

// --- The example package -------------------------------------------------------------------------------------

// Two voxels of a level-1 grid, (0,0,0) and (1,0,0), under one level-0 voxel: a box of 2 x 1 x 1 object units.
void write_example(const std::filesystem::path& path) {
  PackageWriter writer(path);

  Metadata m;
  m.source_file = "box.obj";
  m.bounds_min = {0, 0, 0};
  m.bounds_max = {2, 1, 1};
  m.grid.finest_level = 1;
  m.grid.origin = {0, 0, 0};
  m.grid.voxel_size = 1;
  m.stages["extract-lod-points"] = {{"version", "0.1.0"}, {"parameters", {{"codec", "none"}, {"normal_bits", 12}}}};
  write_metadata(writer, m);

  auto point = [](glm::u16vec3 cell, glm::vec3 normal, glm::vec2 uv, glm::u8vec4 srgba) {
    Point p;
    p.cell = cell;
    p.normal = glm::normalize(normal);
    p.uv = uv;
    p.srgba = srgba;
    return encode_point(p);
  };
  const std::vector<PointRecord> level0 = {point({0, 0, 0}, {0, -1, -1}, {0.5f, 0.5f}, {120, 40, 120, 255})};
  const std::vector<PointRecord> level1 = {point({0, 0, 0}, {-1, -1, -1}, {0.25f, 0.5f}, {200, 40, 40, 255}),
                                           point({1, 0, 0}, {1, -1, -1}, {0.75f, 0.5f}, {40, 40, 200, 255})};

  const std::uint8_t node_mask = 0x03;  // level 0's node: children 0 (x = 0) and 1 (x = 1)
  writer.add(pkg::SectionKind::svo_nodes, 0, std::as_bytes(std::span(&node_mask, 1)),
             {.codec = pkg::Codec::none, .item_count = 1});
  writer.add(pkg::SectionKind::lod_points, 0, encode_lod_points(level0, 0, 12),
             {.codec = pkg::Codec::none, .item_count = 1});
  const auto points1 = encode_lod_points(level1, 1, 12);
  writer.add(pkg::SectionKind::lod_points, 1, points1, {.codec = pkg::Codec::none, .item_count = 2});
  const std::int8_t offsets[2] = {-20, 20};
  write_surface_offsets(writer, 1, offsets, checksum(points1), pkg::Codec::none);

  // One page of 2 x 2 x 2 cells holding points 0 and 1 (Morton codes 0 and 1 inside the page). The directory is
  // assembled here rather than by LookupPagesBuilder, which always stores it with zstd: the example holds no zstd
  // frame, whose bytes would depend on the zstd version.
  const std::uint64_t codes[2] = {0, 1};
  const EncodedPage page = encode_lookup_page({0, 0, 0}, codes, 3, 0, pkg::Codec::none);
  const PageDirectoryHeader directory{{2, 2, 2}, kCellFormatOccupancy, 2, 0, 1};
  std::vector<std::byte> directory_bytes(sizeof directory + sizeof page.entry);
  std::memcpy(directory_bytes.data(), &directory, sizeof directory);
  std::memcpy(directory_bytes.data() + sizeof directory, &page.entry, sizeof page.entry);
  writer.add(pkg::SectionKind::page_directory, 1, directory_bytes, {.codec = pkg::Codec::none, .item_count = 1});
  writer.add(pkg::SectionKind::lookup_pages, 1, page.stored, {.codec = pkg::Codec::none, .item_count = 1});
  const std::vector<std::uint32_t> cells = {0,          1,          kEmptyCell, kEmptyCell,
                                            kEmptyCell, kEmptyCell, kEmptyCell, kEmptyCell};
  const auto layout = CoarseOccupancyLayout::of({2, 2, 2}, 4);
  writer.add(pkg::SectionKind::coarse_occupancy, 1,
             encode_coarse_occupancy(layout, coarse_occupancy_of_cells(layout, {2, 2, 2}, cells)),
             {.codec = pkg::Codec::none, .item_count = 1});

  // level_proxy_mesh[1]: the box [-1, 1] x [-1, 0] x [-1, 0] of normalized object space, exactly the two cells.
  ProxyMesh box;
  for (int i = 0; i < 8; ++i)
    box.positions.push_back({i & 1 ? 1.0f : -1.0f, i & 2 ? 0.0f : -1.0f, i & 4 ? 0.0f : -1.0f});
  box.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                   {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  writer.add(pkg::SectionKind::level_proxy_mesh, 1, encode_proxy_mesh(box),
             {.codec = pkg::Codec::none, .item_count = 12, .flags = 0});
  // proxy_mesh: a tetrahedron that encloses the box (the box's corner (1, 0, 0) lies on its face x + y + z = 1).
  ProxyMesh tetrahedron;
  tetrahedron.positions = {{-1, -1, -1}, {3, -1, -1}, {-1, 3, -1}, {-1, -1, 3}};
  tetrahedron.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  writer.add(pkg::SectionKind::proxy_mesh, pkg::kNoLevel, encode_proxy_mesh(tetrahedron),
             {.codec = pkg::Codec::none, .item_count = 4});
  writer.commit();
}

// The dump a maintainer pastes into SPEC.md: one line per 16 bytes, a new line where each section, the padding
// after it and each TOC entry begin; padding (all zero) is left out, as the page's rule for skipped bytes says.
std::string dump_of(const std::vector<std::byte>& bytes, const PackageReader& reader) {
  std::vector<std::pair<std::uint64_t, std::string>> starts = {{0, "header"}};
  for (const auto& s : reader.sections()) starts.emplace_back(s.offset, s.label());
  std::uint64_t toc = bytes.size() - reader.sections().size() * pkg::kTocEntrySize;
  for (std::size_t i = 0; i < reader.sections().size(); ++i)
    starts.emplace_back(toc + i * pkg::kTocEntrySize, "toc entry " + std::to_string(i));
  std::sort(starts.begin(), starts.end());
  std::ostringstream out;
  char text[32];
  for (std::size_t k = 0; k < starts.size(); ++k) {
    std::uint64_t end = k + 1 < starts.size() ? starts[k + 1].first : bytes.size();
    // Trailing zeros of a section are shown up to its stored size; the padding after it is not.
    std::uint64_t shown = end;
    for (const auto& s : reader.sections())
      if (s.offset == starts[k].first) shown = s.offset + s.stored_size;
    out << "-- " << starts[k].second << "\n";
    for (std::uint64_t at = starts[k].first; at < shown; at += 16) {
      std::snprintf(text, sizeof text, "%06llx ", static_cast<unsigned long long>(at));
      out << text;
      for (std::uint64_t b = at; b < std::min(at + 16, shown); ++b) {
        std::snprintf(text, sizeof text, " %02x", std::to_integer<unsigned>(bytes[b]));
        out << text;
      }
      if (starts[k].second == "metadata") {  // the JSON text beside its bytes
        out << std::string(3 * (at + 16 - std::min(at + 16, shown)) + 2, ' ');
        for (std::uint64_t b = at; b < std::min(at + 16, shown); ++b) {
          const char c = static_cast<char>(bytes[b]);
          out << (c >= 0x20 && c < 0x7f ? c : '.');
        }
      }
      out << "\n";
    }
  }
  return out.str();
}

// The bytes the page's dump gives: each line `OFFSET  HH HH ...  [annotation]` (the hex bytes end at the first
// token that is not two hex digits); bytes a dump skips (an offset past the end of the line before) are zero.
// Returns false with a message for a line that goes backwards.
bool bytes_of_dump(const std::vector<std::string>& lines, std::vector<std::byte>& out, std::string& error) {
  for (const auto& line : lines) {
    std::istringstream s(line);
    std::string token;
    if (!(s >> token) || token.size() != 6 || token.find_first_not_of("0123456789abcdef") != std::string::npos)
      continue;  // a heading or a comment line
    const std::uint64_t offset = std::stoull(token, nullptr, 16);
    if (offset < out.size()) {
      error = "line '" + line + "' starts before the end of the line before it";
      return false;
    }
    out.resize(offset, std::byte{0});
    for (int n = 0; n < 16 && s >> token; ++n) {
      if (token.size() != 2 || token.find_first_not_of("0123456789abcdef") != std::string::npos) break;
      out.push_back(static_cast<std::byte>(std::stoul(token, nullptr, 16)));
    }
  }
  return true;
}

}  // namespace

TEST(SpecExample, TheWriterWritesTheHexDumpOfTheSpecByteForByte) {
  const auto path = test::scratch_dir() / "example.vxp";
  write_example(path);
  const auto bytes = test::read_file(path);
  const PackageReader reader(path);

  std::vector<std::byte> dumped;
  std::string error;
  ASSERT_TRUE(bytes_of_dump(block_after(spec_lines(), "example-package"), dumped, error)) << error;
  EXPECT_EQ(dumped.size(), bytes.size()) << "the writer makes this dump:\n" << dump_of(bytes, reader);
  for (std::size_t i = 0; i < std::min(dumped.size(), bytes.size()); ++i)
    if (dumped[i] != bytes[i]) {
      ADD_FAILURE() << "byte 0x" << std::hex << i << " is 0x" << std::to_integer<unsigned>(bytes[i])
                    << " in the package, 0x" << std::to_integer<unsigned>(dumped[i]) << " in SPEC.md; the writer "
                    << "makes this dump:\n"
                    << dump_of(bytes, reader);
      break;
    }
}

TEST(SpecExample, TheExamplePackageReadsBackAsThePageDescribesIt) {
  const auto path = test::scratch_dir() / "example.vxp";
  write_example(path);
  const PackageReader reader(path);
  reader.verify_padding();
  EXPECT_EQ(reader.major(), 2);
  EXPECT_EQ(reader.minor(), 2);
  EXPECT_EQ(read_metadata(reader).grid.finest_level, 1u);
  const auto level1 = read_lod_level(reader, 1);
  ASSERT_EQ(level1.records.size(), 2u);
  EXPECT_EQ(level1.surface_offsets, (std::vector<std::int8_t>{-20, 20}));
  const LookupPages pages(reader, 1);
  ASSERT_EQ(pages.entries().size(), 1u);
  EXPECT_EQ(pages.read_page(pages.entries()[0])[1], 1u);             // cell (1, 0, 0) holds point 1
  EXPECT_EQ(read_proxy_for_level(reader, 1).triangles.size(), 12u);  // its own proxy
  EXPECT_EQ(read_proxy_for_level(reader, 0).triangles.size(), 4u);   // none of its own or coarser: proxy_mesh
  EXPECT_EQ(verify_surface_offsets(reader, 1), 2u);
}

TEST(SpecFormulas, MortonCodesAreThoseTheTableLists) {
  for (const auto& [row, c] : table("morton", 4)) {
    const auto x = std::stoul(c[0]), y = std::stoul(c[1]), z = std::stoul(c[2]);
    const std::uint64_t code = std::stoull(c[3], nullptr, 0);
    EXPECT_EQ(morton_code(x, y, z), code) << row;
    EXPECT_EQ(morton_decode(code), glm::u32vec3(x, y, z)) << row;
  }
}

TEST(SpecFormulas, OctahedralEncodingAndDecodingGiveTheTablesValues) {
  for (const auto& [row, c] : table("octahedral", 5)) {
    // | n (x, y, z) | s_x | s_y | packed | decoded (x, y, z) |
    glm::vec3 n, decoded;
    ASSERT_EQ(std::sscanf(c[0].c_str(), "(%f, %f, %f)", &n.x, &n.y, &n.z), 3) << row;
    ASSERT_EQ(std::sscanf(c[4].c_str(), "(%f, %f, %f)", &decoded.x, &decoded.y, &decoded.z), 3) << row;
    const std::uint32_t packed = encode_octahedral(n);
    EXPECT_EQ(static_cast<std::int16_t>(packed & 0xffff), std::stoi(c[1])) << row;
    EXPECT_EQ(static_cast<std::int16_t>(packed >> 16), std::stoi(c[2])) << row;
    EXPECT_EQ(packed, std::stoul(c[3], nullptr, 0)) << row;
    const glm::vec3 d = decode_octahedral(packed);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(d[a], decoded[a], 1e-6) << row;  // the page gives 6 decimals
  }
}

TEST(SpecFormulas, NormalsAtRestAreThoseTheTableLists) {
  for (const auto& [row, c] : table("normals-at-rest", 5)) {
    // | k | s | q | zigzag(q) | s' |: q and its zigzag as the lod_points planes hold them for one point at level 0
    const unsigned k = static_cast<unsigned>(std::stoul(c[0]));
    const auto s = static_cast<std::uint16_t>(static_cast<std::int16_t>(std::stoi(c[1])));
    PointRecord r{};
    r.normal = s;  // s_x = s, s_y = 0
    const auto raw = encode_lod_points(std::span(&r, 1), 0, k);
    ASSERT_EQ(raw.size(), 32u + 14u);  // level 0: no occupancy bytes
    const unsigned zigzag = std::to_integer<unsigned>(raw[32]) | std::to_integer<unsigned>(raw[33]) << 8;
    EXPECT_EQ(zigzag, std::stoul(c[3], nullptr, 0)) << row;
    const int q = static_cast<int>(zigzag >> 1) ^ -static_cast<int>(zigzag & 1);
    EXPECT_EQ(q, std::stoi(c[2])) << row;
    const auto decoded = decode_lod_points(raw, 1, 0, "spec row");
    EXPECT_EQ(static_cast<std::int16_t>(decoded[0].normal & 0xffff), std::stoi(c[4])) << row;
    EXPECT_EQ(static_cast<std::int16_t>(normal_at_rest(s, k) & 0xffff), std::stoi(c[4])) << row;
  }
}

TEST(SpecFormulas, OccupancyCodesAreThoseTheTableLists) {
  for (const auto& [row, c] : table("occupancy", 3)) {
    // | b | cells | code |: the cells' Morton codes and the code's bytes in hex, "(no bytes)" for none
    const unsigned bits = static_cast<unsigned>(std::stoul(c[0]));
    std::vector<std::uint64_t> cells;
    std::istringstream cs(c[1]);
    for (std::uint64_t v; cs >> v;) cells.push_back(v);
    std::vector<std::uint8_t> code;
    std::istringstream bs(c[2]);
    for (std::string h; bs >> h;)
      if (h.find_first_not_of("0123456789abcdef") == std::string::npos)
        code.push_back(static_cast<std::uint8_t>(std::stoul(h, nullptr, 16)));
    EXPECT_EQ(encode_occupancy(cells, bits), code) << row;
    EXPECT_EQ(decode_occupancy(code, bits, cells.size(), "spec row"), cells) << row;
  }
}
