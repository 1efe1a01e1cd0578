#include <gtest/gtest.h>

#include "test_support.h"
#include "vxp/formats/error.h"
#include "vxp/formats/metadata.h"
#include "vxp/formats/package_reader.h"
#include "vxp/formats/package_writer.h"
#include "vxp/formats/proxy_mesh.h"

using namespace vxp;

using test::bytes_of;

TEST(PackageRoundTrip, EverySectionKindAndCodecReadsBackExactly) {
  const auto path = test::scratch_dir() / "all.vxp";
  std::vector<std::tuple<pkg::SectionKind, std::uint32_t, pkg::Codec, std::vector<std::byte>>> written;
  {
    PackageWriter writer(path);
    std::uint32_t n = 0;
    for (std::uint32_t k = 1; k <= 9; ++k) {
      const auto kind = static_cast<pkg::SectionKind>(k);
      for (auto codec : {pkg::Codec::none, pkg::Codec::zstd}) {
        const std::uint32_t level = pkg::is_per_level(kind) ? (codec == pkg::Codec::none ? 3 : 4) : pkg::kNoLevel;
        if (!pkg::codec_allowed(kind, codec)) continue;
        if (level == pkg::kNoLevel && codec == pkg::Codec::zstd && kind != pkg::SectionKind::materials) continue;
        if (level == pkg::kNoLevel && codec == pkg::Codec::none && kind == pkg::SectionKind::materials) continue;
        std::vector<std::byte> raw(1000 + 37 * n++, std::byte(k));
        writer.add(kind, level, raw, {.codec = codec, .item_count = n});
        written.emplace_back(kind, level, codec, raw);
      }
    }
    writer.commit();
  }
  const PackageReader reader(path);
  EXPECT_EQ(reader.major(), pkg::kFormatMajor);
  EXPECT_EQ(reader.sections().size(), written.size());
  for (const auto& [kind, level, codec, raw] : written) {
    const SectionInfo* s = reader.find(kind, level);
    ASSERT_NE(s, nullptr) << pkg::section_label(std::uint32_t(kind), level);
    EXPECT_EQ(s->codec, codec);
    EXPECT_EQ(s->offset % pkg::kSectionAlignment, 0u);
    EXPECT_EQ(reader.read(*s), raw);
  }
}

TEST(PackageRoundTrip, MetadataKeepsTheGridTransformBitExact) {
  const auto path = test::scratch_dir() / "meta.vxp";
  Metadata m;
  m.source_file = "models/bunny.obj";
  m.bounds_min = {-0.0946877, 0.0329874, -0.0618736};
  m.bounds_max = {0.0610091, 0.187321, 0.0587997};
  m.grid.finest_level = 11;
  m.grid.origin = {-0.0947640132904053, 0.0329111, -0.0777899};
  m.grid.voxel_size = 0.1 / 3.0;
  m.stages["voxelize"] = {{"version", "0.1.0"}, {"parameters", {{"level", 11}}}};
  {
    PackageWriter writer(path);
    write_metadata(writer, m);
    writer.commit();
  }
  const Metadata r = read_metadata(PackageReader(path));
  EXPECT_EQ(r.source_file, m.source_file);
  EXPECT_EQ(r.bounds_min, m.bounds_min);
  EXPECT_EQ(r.grid.origin, m.grid.origin);
  EXPECT_EQ(r.grid.voxel_size, m.grid.voxel_size);  // exact, not near
  EXPECT_EQ(r.grid.finest_level, 11u);
  EXPECT_EQ(r.stages, m.stages);
}

TEST(PackageRoundTrip, GridTransformMapsNormalizedCornersToTheGridCube) {
  GridTransform g{4, {10, 20, 30}, 0.5};
  EXPECT_EQ(g.normalized_to_object({-1, -1, -1}), (std::array<double, 3>{10, 20, 30}));
  EXPECT_EQ(g.normalized_to_object({1, 1, 1}), (std::array<double, 3>{18, 28, 38}));
  EXPECT_EQ(g.object_to_voxel({11, 20, 30}), (std::array<double, 3>{2, 0, 0}));
  const auto m = g.object_to_voxel_matrix();
  EXPECT_EQ(m[0] * 11 + m[3], 2.0);
}

TEST(PackageRoundTrip, ProxyMeshRoundTripsAndRejectsBadIndices) {
  ProxyMesh mesh;
  mesh.positions = {{-1, -1, -1}, {1, -1, -1}, {0, 1, 1}};
  mesh.triangles = {{0, 1, 2}};
  auto raw = encode_proxy_mesh(mesh);
  const ProxyMesh back = decode_proxy_mesh(raw, "x");
  EXPECT_EQ(back.positions, mesh.positions);
  EXPECT_EQ(back.triangles, mesh.triangles);
  mesh.triangles = {{0, 1, 3}};
  EXPECT_THROW(decode_proxy_mesh(encode_proxy_mesh(mesh), "x"), Error);
  raw.pop_back();
  EXPECT_THROW(decode_proxy_mesh(raw, "x"), Error);
}

TEST(PackageRoundTrip, ReadingOneSectionIgnoresTheBytesOfOthers) {
  // If reading A touched B's bytes, corrupting B would break A's read (or A's checksum would cover B).
  const auto path = test::scratch_dir() / "two.vxp";
  {
    PackageWriter writer(path);
    writer.add(pkg::SectionKind::lod_points, 5, bytes_of(std::string(5000, 'a')), {.codec = pkg::Codec::none});
    writer.add(pkg::SectionKind::lod_points, 6, bytes_of(std::string(5000, 'b')), {.codec = pkg::Codec::none});
    writer.commit();
  }
  std::uint64_t offset_b = 0;
  {
    const PackageReader reader(path);
    offset_b = reader.find(pkg::SectionKind::lod_points, 6)->offset;
  }
  auto bytes = test::read_file(path);
  for (std::uint64_t i = 0; i < 5000; ++i) bytes[offset_b + i] = std::byte{0};
  test::write_file(path, bytes);
  const PackageReader reader(path);
  EXPECT_EQ(reader.read(*reader.find(pkg::SectionKind::lod_points, 5)), bytes_of(std::string(5000, 'a')));
  EXPECT_THROW(reader.read(*reader.find(pkg::SectionKind::lod_points, 6)), Error);
}

TEST(PackageRoundTrip, RewriteReplacesItsSectionsAndKeepsTheOthersByteForByte) {
  const auto path = test::scratch_dir() / "stage.vxp";
  test::write_sphere_package(path);
  std::vector<std::byte> points5_before;
  {
    const PackageReader before(path);
    const auto* s = before.find(pkg::SectionKind::lod_points, 5);
    auto stored = before.stored(*s);
    points5_before.assign(stored.begin(), stored.end());
    // A stage rewrites the proxy in place: the reader of the old file stays valid during the rename.
    PackageWriter writer(path);
    writer.copy_from(before, [](const SectionInfo& s) { return s.kind != pkg::SectionKind::proxy_mesh; });
    ProxyMesh tetra{{{-1, -1, -1}, {1, -1, -1}, {0, 1, -1}, {0, 0, 1}}, {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {2, 0, 3}}};
    writer.add(pkg::SectionKind::proxy_mesh, pkg::kNoLevel, encode_proxy_mesh(tetra), {.item_count = 4});
    writer.commit();
  }
  const PackageReader after(path);
  const auto* proxy = after.find(pkg::SectionKind::proxy_mesh);
  ASSERT_NE(proxy, nullptr);
  EXPECT_EQ(decode_proxy_mesh(after.read(*proxy), "x").triangles.size(), 4u);
  auto stored = after.stored(*after.find(pkg::SectionKind::lod_points, 5));
  EXPECT_TRUE(std::equal(stored.begin(), stored.end(), points5_before.begin(), points5_before.end()));
}

TEST(PackageRoundTrip, UnknownOptionalKindsAreSkippedAndCarriedThrough) {
  const auto dir = test::scratch_dir();
  {
    PackageWriter writer(dir / "a.vxp");
    writer.add(pkg::SectionKind::lod_points, 2, bytes_of("known"), {.codec = pkg::Codec::none});
    SectionInfo future{static_cast<pkg::SectionKind>(77), pkg::kNoLevel, 0, 0, 6, pkg::Codec::none, 0, 0, 0, false};
    writer.add_encoded(future, bytes_of("future"));
    writer.commit();
  }
  const PackageReader reader(dir / "a.vxp");
  ASSERT_EQ(reader.sections().size(), 2u);
  EXPECT_FALSE(reader.sections()[1].known);
  EXPECT_EQ(reader.find(static_cast<pkg::SectionKind>(77)), nullptr);
  PackageWriter copy(dir / "b.vxp");
  copy.copy_from(reader, [](const SectionInfo&) { return true; });
  copy.commit();
  EXPECT_EQ(PackageReader(dir / "b.vxp").sections().size(), 2u);
}

TEST(PackageRoundTrip, TheWriterRefusesWhatReadersWouldRefuse) {
  PackageWriter writer(test::scratch_dir() / "refuse.vxp");
  EXPECT_THROW(writer.add(pkg::SectionKind::lookup_pages, 3, bytes_of("a"), {.codec = pkg::Codec::zstd}), Error);
  EXPECT_THROW(writer.add(pkg::SectionKind::lod_points, pkg::kMaxLevel + 1, bytes_of("a"), {}), Error);
  EXPECT_THROW(writer.add(pkg::SectionKind::proxy_mesh, 2, bytes_of("a"), {}), Error);
}

TEST(PackageRoundTrip, AddingTheSameSectionTwiceIsAUsageError) {
  PackageWriter writer(test::scratch_dir() / "dup.vxp");
  writer.add(pkg::SectionKind::lod_points, 2, bytes_of("a"), {});
  try {
    writer.add(pkg::SectionKind::lod_points, 2, bytes_of("b"), {});
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::usage);
  }
}
