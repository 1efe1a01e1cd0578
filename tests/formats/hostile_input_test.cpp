// Regression tests for hostile inputs found in review: each must be a clear bad_input, quickly.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <zstd.h>

#include <cstring>

#include "test_support.h"
#include "vxp/formats/codec.h"
#include "vxp/formats/error.h"
#include "vxp/formats/lookup_pages.h"
#include "vxp/formats/metadata.h"
#include "vxp/formats/package_reader.h"
#include "vxp/formats/package_writer.h"

using namespace vxp;

using test::bytes_of;

TEST(HostileInput, DeeplyNestedMetadataIsRefusedNotAStackOverflow) {
  const auto path = test::scratch_dir() / "deep.vxp";
  std::string text = R"({"source":{"file":"x","bounds_min":[0,0,0],"bounds_max":[1,1,1]},)"
                     R"("grid":{"finest_level":3,"origin":[0,0,0],"voxel_size":1},"stages":)";
  text += std::string(1000000, '[') + std::string(1000000, ']') + "}";
  {
    PackageWriter writer(path);
    writer.add(pkg::SectionKind::metadata, pkg::kNoLevel, bytes_of(text), {.codec = pkg::Codec::none});
    writer.commit();
  }
  try {
    read_metadata(PackageReader(path));
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::bad_input);
    EXPECT_NE(std::string(e.what()).find("nested deeper"), std::string::npos) << e.what();
  }
}

TEST(HostileInput, AFifoIsRefusedWithoutBlocking) {
  const auto path = test::scratch_dir() / "fifo.vxp";
  ASSERT_EQ(::mkfifo(path.c_str(), 0600), 0);
  EXPECT_THROW(PackageReader reader(path), Error);  // would hang forever in open() without O_NONBLOCK
}

TEST(HostileInput, APageCoordinateOutsideTheGridFindsNoPage) {
  const auto path = test::scratch_dir() / "s.vxp";
  test::write_sphere_package(path);
  const PackageReader reader(path);
  const LookupPages lookup(reader, 5);
  ASSERT_NE(lookup.find({0, 1, 1}), nullptr);
  // Morton codes keep 21 bits per axis: (2^21, 1, 1) would alias (0, 1, 1).
  EXPECT_EQ(lookup.find({1u << 21, 1, 1}), nullptr);
  EXPECT_EQ(lookup.find({4, 0, 0}), nullptr);
}

TEST(HostileInput, ZstdFramesMustDeclareExactlyTheRawSizeAndEndTheSection) {
  std::vector<std::byte> raw(5000, std::byte{7});
  auto stored = encode(pkg::Codec::zstd, raw);
  auto with_tail = stored;
  with_tail.push_back(std::byte{0});
  EXPECT_THROW(decode(pkg::Codec::zstd, with_tail, raw.size(), "x"), Error);
  // A streamed frame without a content size: refused instead of trusting raw_size for the allocation.
  std::vector<std::byte> streamed(ZSTD_compressBound(raw.size()));
  ZSTD_CCtx* cctx = ZSTD_createCCtx();
  ZSTD_CCtx_setParameter(cctx, ZSTD_c_contentSizeFlag, 0);
  const std::size_t n = ZSTD_compress2(cctx, streamed.data(), streamed.size(), raw.data(), raw.size());
  ZSTD_freeCCtx(cctx);
  ASSERT_FALSE(ZSTD_isError(n));
  streamed.resize(n);
  try {
    decode(pkg::Codec::zstd, streamed, raw.size(), "pkg: lod_points[1]");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no content size"), std::string::npos) << e.what();
  }
}

TEST(HostileInput, BytesAfterTheTocAreRefused) {
  const auto path = test::scratch_dir() / "tail.vxp";
  test::write_sphere_package(path);
  auto bytes = test::read_file(path);
  bytes.resize(bytes.size() + 64);
  pkg::Header h;
  std::memcpy(&h, bytes.data(), sizeof h);
  h.file_size = bytes.size();
  std::memcpy(bytes.data(), &h, sizeof h);
  h.header_checksum = checksum(std::span(bytes).first(56));
  std::memcpy(bytes.data(), &h, sizeof h);
  test::write_file(path, bytes);
  EXPECT_THROW(PackageReader reader(path), Error);
}

TEST(HostileInput, RepeatedUnknownOptionalSectionsAreCarriedThrough) {
  const auto dir = test::scratch_dir();
  {
    PackageWriter writer(dir / "a.vxp");
    SectionInfo future{static_cast<pkg::SectionKind>(100), pkg::kNoLevel, 0, 0, 1, pkg::Codec::none, 0, 0, 0, false};
    writer.add_encoded(future, bytes_of("a"));
    writer.add_encoded(future, bytes_of("b"));
    writer.commit();
  }
  const PackageReader reader(dir / "a.vxp");
  PackageWriter copy(dir / "b.vxp");
  EXPECT_NO_THROW(copy.copy_from(reader, [](const SectionInfo&) { return true; }));
  copy.commit();
  EXPECT_EQ(PackageReader(dir / "b.vxp").sections().size(), 2u);
}

TEST(HostileInput, APackageGetsTheUsualFilePermissions) {
  const auto path = test::scratch_dir() / "perm.vxp";
  const mode_t mask = ::umask(022);
  test::write_sphere_package(path);
  ::umask(mask);
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0644u);
}
