// Damaged packages: every kind of damage gives a vxp::Error of kind bad_input naming the file, never a
// crash, a hang or a wrong answer. Run under ASan/UBSan in CI, where an out-of-bounds read would fail.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <random>

#include "test_support.h"
#include "vxp/formats/codec.h"
#include "vxp/formats/error.h"
#include "vxp/formats/lod_points_codec.h"
#include "vxp/formats/lookup_pages.h"
#include "vxp/formats/metadata.h"
#include "vxp/formats/package_reader.h"

using namespace vxp;

namespace {

// Opens the package and reads everything a runtime or inspect could read.
void read_everything(const std::filesystem::path& path) {
  const PackageReader reader(path);
  for (const auto& s : reader.sections()) reader.read(s);
  read_metadata(reader);
  for (auto level : reader.levels(pkg::SectionKind::lod_points)) read_lod_points(reader, level);
  for (auto level : reader.levels(pkg::SectionKind::page_directory)) {
    const LookupPages pages(reader, level);
    for (const auto& e : pages.entries()) pages.read_page(e);
  }
}

// Expects bad_input naming the file (not a crash, not success).
void expect_bad_input(const std::filesystem::path& path, const std::string& context) {
  try {
    read_everything(path);
    ADD_FAILURE() << context << ": damage was not detected";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::bad_input) << context << ": " << e.what();
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << context << ": " << e.what();
  }
}

struct Sample {
  std::filesystem::path dir;
  std::filesystem::path good;
  std::vector<std::byte> bytes;
  pkg::Header header;
  std::vector<SectionInfo> sections;
};

Sample make_sample() {
  Sample s;
  s.dir = test::scratch_dir();
  s.good = s.dir / "good.vxp";
  test::write_sphere_package(s.good);
  s.bytes = test::read_file(s.good);
  std::memcpy(&s.header, s.bytes.data(), sizeof s.header);
  s.sections = PackageReader(s.good).sections();
  return s;
}

// Rewrites the header's and TOC's checksums so that only the structural damage is left to find.
void reseal(std::vector<std::byte>& bytes) {
  pkg::Header h;
  std::memcpy(&h, bytes.data(), sizeof h);
  h.toc_checksum = checksum(std::span(bytes).subspan(h.toc_offset, h.toc_count * h.toc_entry_size));
  std::memcpy(bytes.data(), &h, sizeof h);
  h.header_checksum = checksum(std::span(bytes).first(56));
  std::memcpy(bytes.data(), &h, sizeof h);
}

pkg::TocEntry toc_entry(const std::vector<std::byte>& bytes, const pkg::Header& h, std::size_t i) {
  pkg::TocEntry e;
  std::memcpy(&e, bytes.data() + h.toc_offset + i * h.toc_entry_size, sizeof e);
  return e;
}
void set_toc_entry(std::vector<std::byte>& bytes, const pkg::Header& h, std::size_t i, const pkg::TocEntry& e) {
  std::memcpy(bytes.data() + h.toc_offset + i * h.toc_entry_size, &e, sizeof e);
}

}  // namespace

TEST(PackageCorruption, TheUndamagedSampleReadsCleanly) {
  const Sample s = make_sample();
  EXPECT_NO_THROW(read_everything(s.good));
}

TEST(PackageCorruption, TruncationAtEverySectionBoundaryIsDetected) {
  const Sample s = make_sample();
  std::vector<std::uint64_t> cuts = {0, 1, 8, 63, 64, s.header.toc_offset, s.bytes.size() - 1};
  for (const auto& section : s.sections) {
    cuts.push_back(section.offset);
    cuts.push_back(section.offset + section.stored_size);
  }
  for (auto cut : cuts) {
    const auto path = s.dir / "cut.vxp";
    test::write_file(path, std::vector<std::byte>(s.bytes.begin(), s.bytes.begin() + static_cast<long>(cut)));
    expect_bad_input(path, "truncated at " + std::to_string(cut));
  }
}

TEST(PackageCorruption, TruncationAtRandomOffsetsIsDetected) {
  const Sample s = make_sample();
  std::mt19937_64 rng(42);
  for (int i = 0; i < 100; ++i) {
    const auto cut = rng() % s.bytes.size();
    const auto path = s.dir / "cut.vxp";
    test::write_file(path, std::vector<std::byte>(s.bytes.begin(), s.bytes.begin() + static_cast<long>(cut)));
    expect_bad_input(path, "truncated at " + std::to_string(cut));
  }
}

TEST(PackageCorruption, BitFlipsInHeaderTocAndEverySectionAreDetected) {
  const Sample s = make_sample();
  std::mt19937_64 rng(3);
  std::vector<std::pair<std::uint64_t, std::uint64_t>> regions = {
      {0, pkg::kHeaderSize}, {s.header.toc_offset, s.header.toc_count * pkg::kTocEntrySize}};
  for (const auto& section : s.sections) regions.emplace_back(section.offset, section.stored_size);
  for (const auto& [begin, size] : regions)
    for (int i = 0; i < 12; ++i) {
      auto bytes = s.bytes;
      const auto at = begin + rng() % size;
      bytes[at] ^= std::byte(1u << (rng() % 8));
      const auto path = s.dir / "flip.vxp";
      test::write_file(path, bytes);
      expect_bad_input(path, "bit flip at byte " + std::to_string(at));
    }
}

TEST(PackageCorruption, WrongMagicIsNotAPackage) {
  const Sample s = make_sample();
  auto bytes = s.bytes;
  bytes[1] = std::byte{'W'};
  test::write_file(s.dir / "magic.vxp", bytes);
  try {
    PackageReader r(s.dir / "magic.vxp");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not a vxp package"), std::string::npos) << e.what();
  }
  test::write_file(s.dir / "text.vxp", std::vector<std::byte>(200, std::byte{'#'}));
  expect_bad_input(s.dir / "text.vxp", "text file");
  test::write_file(s.dir / "empty.vxp", {});
  expect_bad_input(s.dir / "empty.vxp", "empty file");
}

TEST(PackageCorruption, ANewerMajorVersionIsRefusedNamingBothVersions) {
  const Sample s = make_sample();
  auto bytes = s.bytes;
  pkg::Header h = s.header;
  h.major = 3;
  h.minor = 3;
  std::memcpy(bytes.data(), &h, sizeof h);
  reseal(bytes);
  test::write_file(s.dir / "v3.vxp", bytes);
  try {
    PackageReader r(s.dir / "v3.vxp");
    FAIL();
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("format 3.3"), std::string::npos) << message;
    EXPECT_NE(message.find("reads format 2.x"), std::string::npos) << message;
  }
}

// Format 1.0 stored 20-byte point records and u32 lookup pages; 2.0 refuses such packages at the header
// rather than misreading their sections (SPEC.md, "Version history").
TEST(PackageCorruption, AFormat1PackageIsRefusedAskingForANewConversion) {
  const Sample s = make_sample();
  auto bytes = s.bytes;
  pkg::Header h = s.header;
  h.major = 1;
  h.minor = 0;
  std::memcpy(bytes.data(), &h, sizeof h);
  reseal(bytes);
  test::write_file(s.dir / "v1.vxp", bytes);
  try {
    PackageReader r(s.dir / "v1.vxp");
    FAIL();
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_EQ(e.kind(), ErrorKind::bad_input);
    EXPECT_NE(message.find("v1.vxp"), std::string::npos) << message;
    EXPECT_NE(message.find("format 1.0"), std::string::npos) << message;
    EXPECT_NE(message.find("reads format 2.x"), std::string::npos) << message;
    EXPECT_NE(message.find("convert the mesh again"), std::string::npos) << message;
  }
}

TEST(PackageCorruption, ANewerMinorVersionIsRead) {
  const Sample s = make_sample();
  auto bytes = s.bytes;
  pkg::Header h = s.header;
  h.minor = 9;
  std::memcpy(bytes.data(), &h, sizeof h);
  reseal(bytes);
  test::write_file(s.dir / "v1.9.vxp", bytes);
  EXPECT_NO_THROW(read_everything(s.dir / "v1.9.vxp"));
}

TEST(PackageCorruption, TocEntriesPastTheEndOverlappingOrMisalignedAreRefused) {
  const Sample s = make_sample();
  struct Case {
    const char* name;
    std::function<void(pkg::TocEntry&, const pkg::TocEntry& next)> damage;
  };
  const std::vector<Case> cases = {
      {"past the end", [&](pkg::TocEntry& e, const auto&) { e.offset = s.bytes.size() + 64; }},
      {"size past the end", [&](pkg::TocEntry& e, const auto&) { e.stored_size = s.bytes.size(); }},
      {"huge size (overflow)", [&](pkg::TocEntry& e, const auto&) { e.stored_size = ~0ull - 8; }},
      {"overlapping", [&](pkg::TocEntry& e, const auto& next) { e.offset = next.offset; }},
      {"misaligned", [&](pkg::TocEntry& e, const auto&) { e.offset += 8; }},
      {"inside the header", [&](pkg::TocEntry& e, const auto&) { e.offset = 0; }},
      {"unknown codec", [&](pkg::TocEntry& e, const auto&) { e.codec = 9; }},
      {"unknown required kind",
       [&](pkg::TocEntry& e, const auto&) {
         e.kind = 1000;
         e.flags |= pkg::kSectionRequired;
       }},
      {"level 40",
       [&](pkg::TocEntry& e, const auto&) {
         e.kind = 3;
         e.level = 40;
       }},
      {"zip bomb raw size", [&](pkg::TocEntry& e, const auto&) { e.raw_size = 1ull << 50; }},
  };
  for (const auto& c : cases) {
    auto bytes = s.bytes;
    // Damage the second section (the first is metadata), using the third as the neighbour.
    auto e = toc_entry(bytes, s.header, 1);
    c.damage(e, toc_entry(bytes, s.header, 2));
    set_toc_entry(bytes, s.header, 1, e);
    reseal(bytes);
    const auto path = s.dir / "toc.vxp";
    test::write_file(path, bytes);
    expect_bad_input(path, c.name);
  }
}

TEST(PackageCorruption, AHeaderClaimingAHugeTocIsRefusedWithoutAllocating) {
  const Sample s = make_sample();
  for (std::uint64_t count : {std::uint64_t{1} << 40, ~std::uint64_t{0}, std::uint64_t{s.bytes.size() / 64 + 1}}) {
    auto bytes = s.bytes;
    pkg::Header h = s.header;
    h.toc_count = count;
    std::memcpy(bytes.data(), &h, sizeof h);
    h.header_checksum = checksum(std::span(bytes).first(56));
    std::memcpy(bytes.data(), &h, sizeof h);
    test::write_file(s.dir / "toc.vxp", bytes);
    expect_bad_input(s.dir / "toc.vxp", "toc_count " + std::to_string(count));
  }
}

TEST(PackageCorruption, AMissingFileIsBadInputNamingIt) {
  try {
    PackageReader r("/nonexistent/x.vxp");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::bad_input);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/x.vxp"), std::string::npos);
  }
}

// The bytes between sections are padding, covered by no checksum: opening and reading ignore them,
// PackageReader::verify_padding refuses any that is not zero and names its offset (SPEC.md, "Conventions").
TEST(PackageCorruption, ANonZeroPaddingByteIsFoundByVerifyPaddingAtItsOffset) {
  const Sample s = make_sample();
  EXPECT_NO_THROW(PackageReader(s.good).verify_padding());
  std::vector<std::uint64_t> padding;
  std::vector<SectionInfo> sections = s.sections;
  std::sort(sections.begin(), sections.end(), [](auto& a, auto& b) { return a.offset < b.offset; });
  std::uint64_t at = pkg::kHeaderSize;
  for (const auto& section : sections) {
    for (std::uint64_t i = at; i < section.offset; ++i) padding.push_back(i);
    at = section.offset + section.stored_size;
  }
  for (std::uint64_t i = at; i < s.header.toc_offset; ++i) padding.push_back(i);
  ASSERT_FALSE(padding.empty());
  for (std::uint64_t i : padding) ASSERT_EQ(s.bytes[i], std::byte{0}) << "the writer left byte " << i << " non-zero";
  std::mt19937_64 rng(11);
  for (int k = 0; k < 20; ++k) {
    const std::uint64_t offset = padding[rng() % padding.size()];
    auto bytes = s.bytes;
    bytes[offset] = std::byte{1};
    const auto path = s.dir / "padding.vxp";
    test::write_file(path, bytes);
    EXPECT_NO_THROW(read_everything(path)) << "padding is not read when sections are";
    try {
      PackageReader(path).verify_padding();
      ADD_FAILURE() << "byte " << offset << " not found";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::bad_input);
      EXPECT_NE(std::string(e.what()).find(path.string() + ": padding after "), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("byte " + std::to_string(offset) + " is 0x01"), std::string::npos)
          << e.what();
    }
  }
}
