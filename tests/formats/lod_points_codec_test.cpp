// The lod_points section at rest: records decoded equal the records encoded (normals within the stated
// bound of their bits, everything else exactly), and damaged sections are bad input naming the section.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include <glm/geometric.hpp>

#include "test_support.h"
#include "vxp/formats/error.h"
#include "vxp/formats/lod_points_codec.h"
#include "vxp/formats/package_reader.h"
#include "vxp/formats/package_writer.h"

using namespace vxp;

namespace {

double angle_degrees(glm::vec3 a, glm::vec3 b) {
  const glm::dvec3 x = glm::normalize(glm::dvec3(a)), y = glm::normalize(glm::dvec3(b));
  return std::atan2(glm::length(glm::cross(x, y)), glm::dot(x, y)) * 180 / M_PI;
}

// Records with every field varying: the sphere's cells and normals, random uv, colour and material.
std::vector<PointRecord> sample_records(std::uint32_t level) {
  std::mt19937 rng(level);
  std::vector<PointRecord> records;
  for (Point p : test::sphere_points(level)) {
    p.uv = {std::uniform_real_distribution<float>()(rng), std::uniform_real_distribution<float>()(rng)};
    p.srgba = {rng() & 0xff, rng() & 0xff, rng() & 0xff, rng() & 0xff};
    p.material = static_cast<std::uint16_t>(rng());
    records.push_back(encode_point(p));
  }
  return records;
}

void expect_bad_input(std::span<const std::byte> raw, std::uint64_t count, std::uint32_t level,
                      const std::string& context) {
  try {
    decode_lod_points(raw, count, level, "pkg.vxp: lod_points[5]");
    ADD_FAILURE() << context << ": accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::bad_input) << context << ": " << e.what();
    EXPECT_NE(std::string(e.what()).find("pkg.vxp: lod_points[5]"), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(LodPointsCodec, SixteenBitNormalsGiveTheRecordsBackExactly) {
  const auto records = sample_records(5);
  ASSERT_GT(records.size(), 1000u);
  const auto decoded = decode_lod_points(encode_lod_points(records, 5, 16), records.size(), 5, "test");
  ASSERT_EQ(decoded.size(), records.size());
  EXPECT_EQ(std::memcmp(decoded.data(), records.data(), records.size() * sizeof(PointRecord)), 0);
}

TEST(LodPointsCodec, FewerNormalBitsKeepEveryOtherFieldAndStayWithinTheBound) {
  const auto records = sample_records(5);
  for (unsigned bits = kMinNormalBits; bits <= 16; ++bits) {
    const auto decoded = decode_lod_points(encode_lod_points(records, 5, bits), records.size(), 5, "test");
    ASSERT_EQ(decoded.size(), records.size());
    double worst = 0;
    for (std::size_t i = 0; i < records.size(); ++i) {
      const PointRecord &a = records[i], &b = decoded[i];
      ASSERT_TRUE(a.x == b.x && a.y == b.y && a.z == b.z) << "point " << i;
      ASSERT_EQ(a.material, b.material);
      ASSERT_EQ(a.uv, b.uv);
      ASSERT_EQ(a.srgba, b.srgba);
      worst = std::max(worst, angle_degrees(decode_octahedral(a.normal), decode_octahedral(b.normal)));
    }
    EXPECT_LE(worst, normal_max_error_degrees(bits)) << bits << " bits";
  }
}

TEST(LodPointsCodec, TheStatedNormalBoundHoldsAgainstTheUnitNormal) {
  // From the float normal through the record (16 bits) to `bits` at rest and back: what a stage promises.
  std::mt19937 rng(3);
  std::normal_distribution<float> g;
  std::vector<glm::vec3> normals = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (int i = 0; i < 100000; ++i) normals.push_back(glm::normalize(glm::vec3(g(rng), g(rng), g(rng))));
  std::vector<PointRecord> records;
  for (std::size_t i = 0; i < normals.size(); ++i) {
    Point p;
    p.cell = glm::u16vec3(morton_decode(i));
    p.normal = normals[i];
    records.push_back(encode_point(p));
  }
  for (unsigned bits = kMinNormalBits; bits <= 16; ++bits) {
    const auto decoded = decode_lod_points(encode_lod_points(records, 6, bits), records.size(), 6, "test");
    double worst = 0;
    for (std::size_t i = 0; i < normals.size(); ++i)
      worst = std::max(worst, angle_degrees(normals[i], decode_octahedral(decoded[i].normal)));
    EXPECT_LE(worst, normal_max_error_degrees(bits)) << bits << " bits";
  }
}

TEST(LodPointsCodec, EncodingDecodedRecordsAgainGivesTheSameBytes) {
  const auto records = sample_records(4);
  const auto once = encode_lod_points(records, 4, 12);
  const auto twice = encode_lod_points(decode_lod_points(once, records.size(), 4, "test"), 4, 12);
  EXPECT_EQ(once, twice) << "normals drift when a stage rewrites lod_points";
}

TEST(LodPointsCodec, EmptyAndSingleCellLevelsRoundTrip) {
  EXPECT_TRUE(decode_lod_points(encode_lod_points({}, 3), 0, 3, "test").empty());
  Point p;
  p.normal = {0, 0, -1};
  const std::vector<PointRecord> one = {encode_point(p)};
  const auto decoded = decode_lod_points(encode_lod_points(one, 0, 16), 1, 0, "test");
  ASSERT_EQ(decoded.size(), 1u);
  EXPECT_EQ(std::memcmp(&decoded[0], &one[0], sizeof(PointRecord)), 0);
}

TEST(LodPointsCodec, EncoderRefusesRecordsOutOfOrderOrOutsideTheGrid) {
  Point a, b;
  a.cell = {1, 0, 0};
  b.cell = {0, 1, 0};
  const std::vector<PointRecord> ordered = {encode_point(a), encode_point(b)}, reversed = {ordered[1], ordered[0]};
  EXPECT_NO_THROW(encode_lod_points(ordered, 1));
  EXPECT_THROW(encode_lod_points(reversed, 1), Error);
  a.cell = {2, 0, 0};
  EXPECT_THROW(encode_lod_points(std::vector<PointRecord>{encode_point(a)}, 1), Error);
  EXPECT_THROW(encode_lod_points(ordered, 1, 7), Error);
  EXPECT_THROW(encode_lod_points(ordered, 1, 17), Error);
}

TEST(LodPointsCodec, DamagedSectionsAreBadInputNamingTheSection) {
  const auto records = sample_records(5);
  const auto raw = encode_lod_points(records, 5, 12);
  const std::uint64_t n = records.size();
  LodPointsHeader header{};
  std::memcpy(&header, raw.data(), sizeof header);

  expect_bad_input(std::span(raw).first(20), n, 5, "shorter than the header");
  expect_bad_input(std::span(raw).first(raw.size() - 1), n, 5, "a plane cut short");
  expect_bad_input(std::span(raw).first(raw.size() - n), n, 5, "a plane missing");
  expect_bad_input(raw, n + 1, 5, "the TOC counts another point");
  expect_bad_input(raw, n, 6, "the TOC says another level");
  auto patched = [&](auto change) {
    auto bytes = raw;
    LodPointsHeader h = header;
    change(h);
    std::memcpy(bytes.data(), &h, sizeof h);
    return bytes;
  };
  expect_bad_input(patched([](LodPointsHeader& h) { h.normal_bits = 40; }), n, 5, "normal bits");
  expect_bad_input(patched([](LodPointsHeader& h) { h.reserved = 1; }), n, 5, "reserved field");
  expect_bad_input(patched([](LodPointsHeader& h) { h.cells_bytes = ~0ull; }), n, 5, "occupancy code past the end");
  expect_bad_input(patched([](LodPointsHeader& h) { h.cells_bytes += 14; }), n, 5, "occupancy code of wrong length");
  // A normal delta that leaves the 12-bit octahedral square.
  auto wild = raw;
  const std::size_t planes = sizeof header + header.cells_bytes;
  wild[planes + n] = std::byte{0xff};  // high byte of point 0's x delta
  expect_bad_input(wild, n, 5, "normal outside the square");
  // A mask byte of the occupancy code zeroed.
  auto holes = raw;
  holes[sizeof header + 1] = std::byte{0};
  expect_bad_input(holes, n, 5, "zero mask");
}

TEST(LodPointsCodec, ReadLodPointsNamesTheFileAndTheMissingLevel) {
  const auto path = test::scratch_dir() / "sphere.vxp";
  test::write_sphere_package(path);
  const PackageReader reader(path);
  EXPECT_EQ(read_lod_points(reader, 5).size(), test::sphere_points(5).size());
  try {
    read_lod_points(reader, 9);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::bad_input);
    EXPECT_NE(std::string(e.what()).find("lod_points[9]"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
}
