// The streamed octree and the streamed conversion against the paths that hold everything in memory: subtrees and
// the levels above them give build_svo's cells bit for bit, `convert` gives write_converted_package's sections
// byte for byte, and the package bytes do not depend on the thread count.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <map>

#include "../voxelize/analytic_meshes.h"
#include "test_support.h"
#include "tools/convert/convert.h"
#include "tools/inspect/inspect.h"
#include "tools/svo/octree_stream.h"
#include "tools/svo/package_stages.h"
#include "vxp/formats/package_reader.h"

using namespace vxp;

namespace {

// A torus with uvs, two materials of different colours and a texture-free second material, so that every
// attribute is really computed.
TriangleSoup attributed_torus() {
  TriangleSoup soup = test::torus(1.0, 0.35, 64, 32);
  for (std::size_t c = 0; c < soup.corners.size(); ++c)
    soup.uvs.push_back(
        {static_cast<float>(soup.corners[c][0] * 0.3 + 0.5), static_cast<float>(soup.corners[c][1] * 0.3 + 0.5)});
  soup.materials.push_back(Material{"second", {0.1f, 0.9f, 0.2f}, -1});
  for (std::size_t t = 0; t < soup.material.size(); t += 3) soup.material[t] = 1;
  return soup;
}

std::vector<std::byte> stored_bytes(const PackageReader& reader, const SectionInfo& s) {
  const auto bytes = reader.stored(s);
  return {bytes.begin(), bytes.end()};
}

}  // namespace

TEST(OctreeStream, SubtreesAndTheLevelsAboveThemGiveBuildSvosCellsBitForBit) {
  VoxelizeOptions options;
  options.level = 8;
  const VoxelGridSet grids = voxelize(attributed_torus(), options, "torus");
  const SparseVoxelOctree svo = octree_of(grids);
  const RecordOptions records;

  // The finest voxels in Morton order, cut into subtrees of depth 3 (8^3 cells), streamed.
  std::vector<LevelCell> finest;
  for (std::size_t i = 0; i < svo.levels[8].codes.size(); ++i)
    finest.push_back({svo.levels[8].codes[i], svo.levels[8].cells[i], 0});
  const unsigned depth = 3;
  std::map<std::uint32_t, LevelRun> levels;
  CoarseLevels coarse(8 - depth, records);
  for (std::size_t i = 0; i < finest.size();) {
    std::size_t j = i;
    while (j < finest.size() && (finest[j].code >> (3 * depth)) == (finest[i].code >> (3 * depth))) ++j;
    SubtreeLevels subtree;
    build_subtree(std::span(finest).subspan(i, j - i), depth, records, subtree);
    for (unsigned k = 0; k < depth; ++k) {
      LevelRun& run = levels[8 - k];
      const LevelRun& part = subtree.runs[k];
      run.codes.insert(run.codes.end(), part.codes.begin(), part.codes.end());
      run.records.insert(run.records.end(), part.records.begin(), part.records.end());
      run.offsets.insert(run.offsets.end(), part.offsets.begin(), part.offsets.end());
      run.child_masks.insert(run.child_masks.end(), part.child_masks.begin(), part.child_masks.end());
    }
    coarse.add(subtree.root);
    i = j;
  }
  coarse.finish();
  for (std::uint32_t level = 0; level <= 8 - depth; ++level) levels[level] = coarse.runs()[level];

  for (std::uint32_t level = 0; level <= 8; ++level) {
    SCOPED_TRACE("level " + std::to_string(level));
    const SvoLevel& expected = svo.levels[level];
    const LevelRun& got = levels[level];
    ASSERT_EQ(got.codes, expected.codes);
    const auto expected_records = lod_point_records(expected);
    ASSERT_EQ(got.records.size(), expected_records.size());
    EXPECT_EQ(0, std::memcmp(got.records.data(), expected_records.data(), got.records.size() * sizeof(PointRecord)));
    if (level < 8) {
      EXPECT_EQ(got.child_masks, expected.child_masks);
    } else {
      EXPECT_TRUE(got.child_masks.empty());
    }
    for (std::size_t i = 0; i < expected.cells.size(); ++i)
      ASSERT_EQ(got.offsets[i], surface_offset(expected.cells[i], expected_records[i], records)) << "cell " << i;
  }
}

TEST(StreamedConvert, WritesTheSectionsOfTheOctreeBuiltInMemoryByteForByte) {
  const auto dir = test::scratch_dir();
  const TriangleSoup soup = attributed_torus();
  ConversionParameters parameters;
  parameters.level = 7;
  convert_soup(soup, "torus", dir / "streamed.vxp", parameters);

  VoxelizeOptions options;
  options.level = 7;
  const VoxelGridSet grids = voxelize(soup, options, "torus");
  write_converted_package(octree_of(grids), package_metadata(grids), {}, dir / "in-memory.vxp");

  const PackageReader a(dir / "streamed.vxp"), b(dir / "in-memory.vxp");
  EXPECT_GT(verify_package(a), 0u);
  std::size_t compared = 0;
  for (const SectionInfo& s : b.sections()) {
    if (s.kind == pkg::SectionKind::metadata) continue;
    const SectionInfo* t = a.find(s.kind, s.level);
    ASSERT_NE(t, nullptr) << s.label();
    EXPECT_EQ(stored_bytes(a, *t), stored_bytes(b, s)) << s.label();
    ++compared;
  }
  EXPECT_EQ(compared + 1, a.sections().size());  // and nothing else but the metadata
  EXPECT_NE(a.find(pkg::SectionKind::surface_offsets, 7), nullptr);
}

TEST(StreamedConvert, PackageBytesAreTheSameWithOneTwoAndFourThreads) {
  const auto dir = test::scratch_dir();
  const TriangleSoup soup = attributed_torus();
  ConversionParameters parameters;
  parameters.level = 8;
  std::vector<std::vector<std::byte>> bytes;
  for (int threads : {1, 2, 4}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    const auto path = dir / ("t" + std::to_string(threads) + ".vxp");
    const nlohmann::json report = convert_soup(soup, "torus", path, parameters);
    EXPECT_EQ(report["threads"], threads);
    bytes.push_back(test::read_file(path));
  }
  ASSERT_GT(bytes[0].size(), 10000u);
  EXPECT_TRUE(bytes[1] == bytes[0]) << "2 threads";
  EXPECT_TRUE(bytes[2] == bytes[0]) << "4 threads";
}

TEST(StreamedConvert, TheReportComesFromTheTableOfContentsWritten) {
  const auto dir = test::scratch_dir();
  ConversionParameters parameters;
  parameters.level = 6;
  const nlohmann::json report = convert_soup(test::icosphere({0, 0, 0}, 1.0, 3), "sphere", dir / "s.vxp", parameters);
  const PackageReader reader(dir / "s.vxp");
  EXPECT_EQ(report["package_bytes"], reader.file_size());
  EXPECT_EQ(report["voxels"], reader.find(pkg::SectionKind::lod_points, 6)->item_count);
  // The same levels summary as inspect shows of the package.
  const nlohmann::json inspected = inspect_package(reader);
  EXPECT_EQ(report["levels"], inspected["levels"]);
  std::vector<std::string> stages;
  for (const auto& s : report["stages"]) {
    stages.push_back(s["stage"]);
    EXPECT_GE(s["cpu_seconds"].get<double>(), 0.0);
  }
  EXPECT_EQ(stages, (std::vector<std::string>{"voxelize", "octree", "build-svo", "extract-lod-points", "bake-lookup",
                                              "simplify-proxy"}));
}
