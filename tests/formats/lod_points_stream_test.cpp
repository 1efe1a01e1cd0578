// The streaming encoders against the whole-set ones they replace in the pipeline: the occupancy code built one cell
// at a time is encode_occupancy's, lod_points appended run by run are encode_lod_points' raw bytes, a section
// compressed from its pieces on any number of zstd workers decodes to the same bytes and is the same frame for
// every number of workers, and the normal a reader decodes at rest is normal_at_rest's.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <set>

#include "test_support.h"
#include "vxp/formats/codec.h"
#include "vxp/formats/error.h"
#include "vxp/formats/lod_points_codec.h"
#include "vxp/formats/occupancy_code.h"
#include "vxp/formats/zstd_stream.h"

using namespace vxp;

namespace {

std::vector<std::uint64_t> random_codes(unsigned bits, std::size_t count, std::uint32_t seed) {
  std::mt19937_64 rng(seed);
  std::set<std::uint64_t> set;
  const std::uint64_t limit = bits >= 64 ? ~0ull : (1ull << bits);
  while (set.size() < count && set.size() < limit) set.insert(rng() % limit);
  return {set.begin(), set.end()};
}

std::vector<PointRecord> sphere_records(std::uint32_t level) {
  std::mt19937 rng(level);
  std::vector<PointRecord> records;
  for (Point p : test::sphere_points(level)) {
    p.uv = {std::uniform_real_distribution<float>()(rng), std::uniform_real_distribution<float>()(rng)};
    p.srgba = {rng() & 0xff, rng() & 0xff, rng() & 0xff, 255};
    p.material = static_cast<std::uint16_t>(rng() % 3);
    records.push_back(encode_point(p));
  }
  return records;
}

std::vector<std::byte> joined(const std::vector<std::span<const std::byte>>& pieces) {
  std::vector<std::byte> out;
  for (const auto piece : pieces) out.insert(out.end(), piece.begin(), piece.end());
  return out;
}

}  // namespace

TEST(OccupancyEncoder, OneCellAtATimeGivesTheWholeSetsCode) {
  for (unsigned bits : {1u, 2u, 3u, 4u, 8u, 12u, 15u, 24u, 33u}) {
    for (std::size_t count : {std::size_t(1), std::size_t(2), std::size_t(37), std::size_t(4000)}) {
      const auto codes = random_codes(bits, count, bits * 1000 + static_cast<std::uint32_t>(count));
      OccupancyEncoder encoder(bits);
      for (const auto code : codes) encoder.append(code);
      std::vector<std::uint8_t> streamed;
      encoder.write_to(streamed);
      EXPECT_EQ(encoder.count(), codes.size());
      EXPECT_EQ(encoder.size(), streamed.size());
      EXPECT_EQ(streamed, encode_occupancy(codes, bits)) << bits << " bits, " << codes.size() << " cells";
      EXPECT_EQ(decode_occupancy(streamed, bits, codes.size(), "test"), codes);
    }
  }
}

TEST(OccupancyEncoder, RefusesCellsOutOfOrderOrRange) {
  OccupancyEncoder encoder(6);
  encoder.append(5);
  EXPECT_THROW(encoder.append(5), Error);
  EXPECT_THROW(encoder.append(4), Error);
  EXPECT_THROW(encoder.append(64), Error);
  encoder.append(63);
  EXPECT_EQ(encoder.count(), 2u);
}

TEST(LodPointsEncoder, RunsAppendedOneByOneGiveTheWholeLevelsRawBytes) {
  const auto records = sphere_records(6);
  ASSERT_GT(records.size(), 2000u);
  LodPointsEncoder encoder(6);
  std::vector<std::uint64_t> codes;
  for (const auto& r : records) codes.push_back(morton_code(r.x, r.y, r.z));
  // Uneven runs, single points among them.
  for (std::size_t i = 0, step = 1; i < records.size(); i += step, step = step * 3 % 97 + 1) {
    const std::size_t n = std::min(step, records.size() - i);
    if (n == 1)
      encoder.append(records[i]);
    else
      encoder.append(std::span(codes).subspan(i, n), std::span(records).subspan(i, n));
  }
  const auto raw = joined(encoder.raw_pieces());
  EXPECT_EQ(raw.size(), encoder.raw_size());
  EXPECT_EQ(raw, encode_lod_points(records, 6));
}

TEST(LodPointsEncoder, RefusesAPointBeforeThePreviousAndKeepsWhatCameBefore) {
  const auto records = sphere_records(4);
  LodPointsEncoder encoder(4);
  encoder.append(records[0]);
  encoder.append(records[1]);
  EXPECT_THROW(encoder.append(records[0]), Error);
  EXPECT_EQ(encoder.count(), 2u);
  EXPECT_EQ(joined(encoder.raw_pieces()), encode_lod_points(std::span(records).first(2), 4));
}

TEST(ZstdPieces, ASectionCompressedFromItsPiecesIsTheSameFrameForAnyNumberOfWorkers) {
  const auto records = sphere_records(8);
  LodPointsEncoder encoder(8);
  for (const auto& r : records) encoder.append(r);
  const auto pieces = encoder.raw_pieces();
  const auto raw = joined(pieces);
  ASSERT_GT(raw.size(), 1u << 20);  // more than one zstd job
  const auto one = zstd_compress_pieces(pieces, kDefaultZstdLevel, 1);
  EXPECT_EQ(decode(pkg::Codec::zstd, one, raw.size(), "test"), raw);
  for (int workers : {2, 3, 4}) EXPECT_TRUE(zstd_compress_pieces(pieces, kDefaultZstdLevel, workers) == one) << workers;
  // Single-threaded: another frame of the same bytes.
  EXPECT_EQ(decode(pkg::Codec::zstd, zstd_compress_pieces(pieces, kDefaultZstdLevel, 0), raw.size(), "test"), raw);
}

TEST(ZstdContext, GivesTheBytesOfTheOneShotEncoder) {
  ZstdContext context;
  for (std::size_t size : {0u, 7u, 300u, 5000u}) {
    std::vector<std::byte> raw(size);
    for (std::size_t i = 0; i < size; ++i) raw[i] = std::byte(i * 7 % 13);
    EXPECT_EQ(context.compress(raw, kDefaultZstdLevel), encode(pkg::Codec::zstd, raw)) << size;
  }
}

TEST(NormalAtRest, IsTheNormalAReaderDecodes) {
  const auto records = sphere_records(5);
  for (unsigned bits : {8u, 12u, 16u}) {
    const auto decoded = decode_lod_points(encode_lod_points(records, 5, bits), records.size(), 5, "test");
    for (std::size_t i = 0; i < records.size(); ++i)
      ASSERT_EQ(normal_at_rest(records[i].normal, bits), decoded[i].normal) << bits << " bits, point " << i;
  }
}
