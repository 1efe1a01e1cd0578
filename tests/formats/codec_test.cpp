#include <gtest/gtest.h>

#include <random>

#include "vxp/formats/codec.h"
#include "vxp/formats/error.h"

using namespace vxp;

namespace {
std::vector<std::byte> sample_bytes(std::size_t n) {
  std::mt19937 rng(7);
  std::vector<std::byte> out(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = std::byte(i % 17 == 0 ? rng() & 0xff : i & 0x3);
  return out;
}
}  // namespace

TEST(Codec, NoneAndZstdRoundTripExactly) {
  for (std::size_t n : {0u, 1u, 63u, 4096u, 1u << 20}) {
    const auto raw = sample_bytes(n);
    for (auto codec : {pkg::Codec::none, pkg::Codec::zstd}) {
      const auto stored = encode(codec, raw);
      EXPECT_EQ(decode(codec, stored, raw.size(), "test"), raw) << "codec " << pkg::codec_name(codec) << " n=" << n;
    }
  }
}

TEST(Codec, ZstdShrinksRedundantData) {
  const auto raw = sample_bytes(1 << 20);
  EXPECT_LT(encode(pkg::Codec::zstd, raw).size(), raw.size() / 4);
}

TEST(Codec, WrongRawSizeIsBadInput) {
  const auto raw = sample_bytes(1000);
  const auto stored = encode(pkg::Codec::zstd, raw);
  try {
    decode(pkg::Codec::zstd, stored, 999, "pkg.vxp: lod_points[3]");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::bad_input);
    EXPECT_NE(std::string(e.what()).find("pkg.vxp: lod_points[3]"), std::string::npos) << e.what();
  }
  EXPECT_THROW(decode(pkg::Codec::none, raw, 1001, "x"), Error);
}

TEST(Codec, DecompressionBombIsRefusedBeforeAllocating) {
  const auto stored = encode(pkg::Codec::zstd, sample_bytes(100));
  // 2^40 bytes from a ~60-byte frame is beyond what zstd can produce: refused without allocating a TiB.
  EXPECT_THROW(decode(pkg::Codec::zstd, stored, 1ull << 40, "x"), Error);
}

TEST(Codec, GarbageIsNotAZstdFrame) {
  std::vector<std::byte> garbage(64, std::byte{0x5a});
  EXPECT_THROW(decode(pkg::Codec::zstd, garbage, 128, "x"), Error);
}

TEST(Codec, DracoCannotEncodeRawBytes) { EXPECT_THROW(encode(pkg::Codec::draco, sample_bytes(10)), Error); }

TEST(Codec, ChecksumIsXxh3AndSeesEveryBit) {
  auto raw = sample_bytes(4096);
  const auto before = checksum(raw);
  raw[2048] ^= std::byte{0x01};
  EXPECT_NE(checksum(raw), before);
  // XXH3-64 of the empty input, seed 0 (the xxHash reference value).
  EXPECT_EQ(checksum({}), 0x2D06800538D394C2ull);
}
