// `vxp voxelize` as a user runs it: exit codes, --json, real models from the shared folder.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <fstream>

#include <nlohmann/json.hpp>

#include "analytic_meshes.h"
#include "test_support.h"

namespace vxp::test {
namespace {

const std::filesystem::path kModels = VXP_SHARED_MODELS;

struct CommandResult {
  int exit_code;
  std::string out;
};

CommandResult run_vxp(const std::string& arguments) {
  const std::string command = std::string(VXP_BINARY) + " " + arguments + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  std::string out;
  std::array<char, 4096> buffer;
  while (std::size_t n = fread(buffer.data(), 1, buffer.size(), pipe)) out.append(buffer.data(), n);
  const int status = pclose(pipe);
  return {WEXITSTATUS(status), out};
}

const char* kTetrahedronOff = "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";

TEST(VoxelizeCli, JsonReportsTrianglesVoxelsTimeAndPeakMemory) {
  const auto dir = scratch_dir();
  std::ofstream(dir / "t.off") << kTetrahedronOff;
  const CommandResult run =
      run_vxp("voxelize " + (dir / "t.off").string() + " -o " + (dir / "t.vdb").string() + " --level 5 --json");
  ASSERT_EQ(run.exit_code, 0) << run.out;
  const auto json = nlohmann::json::parse(run.out);
  EXPECT_EQ(json["triangles"], 4);
  EXPECT_GT(json["voxels"].get<std::uint64_t>(), 0u);
  EXPECT_GT(json["peak_rss_bytes"].get<std::uint64_t>(), 0u);
  EXPECT_TRUE(json.contains("seconds"));
  EXPECT_EQ(read_voxel_vdb(dir / "t.vdb").surface->activeVoxelCount(), json["voxels"].get<std::uint64_t>());
}

TEST(VoxelizeCli, BadInputExitsWith2AndNamesTheFile) {
  const auto dir = scratch_dir();
  std::ofstream(dir / "bad.off") << "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n";
  const CommandResult run =
      run_vxp("voxelize " + (dir / "bad.off").string() + " -o " + (dir / "bad.vdb").string() + " --level 5");
  EXPECT_EQ(run.exit_code, 2) << run.out;
  EXPECT_NE(run.out.find("bad.off: face 0: vertex index 7 out of range"), std::string::npos) << run.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.vdb"));
}

TEST(VoxelizeCli, ALevelOutOfRangeIsAUsageError) {
  const auto dir = scratch_dir();
  std::ofstream(dir / "t.off") << kTetrahedronOff;
  EXPECT_EQ(
      run_vxp("voxelize " + (dir / "t.off").string() + " -o " + (dir / "t.vdb").string() + " --level 0").exit_code, 1);
}

TEST(VoxelizeCli, TheStanfordBunnySurfaceIsCoveredEverywhere) {
  const auto bunny = kModels / "stanford-bunny/bunny.obj";
  if (!std::filesystem::exists(bunny)) GTEST_SKIP() << bunny << " is absent";
  const auto out = scratch_dir() / "bunny.vdb";
  const CommandResult run =
      run_vxp("voxelize " + bunny.string() + " -o " + out.string() + " --level 8 --threads 2 --json");
  ASSERT_EQ(run.exit_code, 0) << run.out;
  const VoxelGridSet grids = read_voxel_vdb(out);
  const TriangleSoup soup = import_mesh(bunny);
  EXPECT_EQ(soup.triangle_count(), 69451u);
  auto surface = grids.surface->getConstAccessor();
  for (const auto& p : sample_surface(soup, 200000, 99)) {
    const auto v = voxel_of(grids.grid, {p.x, p.y, p.z});
    ASSERT_TRUE(surface.isValueOn(openvdb::Coord(v[0], v[1], v[2])));
  }
}

TEST(VoxelizeCli, SpotWithTextureOnTheCommandLineGetsTexturedColours) {
  const auto spot = kModels / "spot/spot_triangulated.obj";
  const auto texture = kModels / "spot/spot_texture.png";
  if (!std::filesystem::exists(spot) || !std::filesystem::exists(texture)) GTEST_SKIP() << spot << " is absent";
  const auto out = scratch_dir() / "spot.vdb";
  const CommandResult run =
      run_vxp("voxelize " + spot.string() + " -o " + out.string() + " --level 7 --texture " + texture.string());
  ASSERT_EQ(run.exit_code, 0) << run.out;
  const VoxelGridSet grids = read_voxel_vdb(out);
  // The texture has dark patches on a light coat: colours must vary widely across the voxels.
  auto albedo = grids.albedo->getConstAccessor();
  float lo = 1e9f, hi = -1e9f;
  for (auto it = grids.surface->cbeginValueOn(); it; ++it) {
    const auto a = albedo.getValue(it.getCoord());
    lo = std::min(lo, a.x() + a.y() + a.z());
    hi = std::max(hi, a.x() + a.y() + a.z());
  }
  EXPECT_GT(hi - lo, 1.0f);
  // Without --texture, one uniform white.
  const CommandResult plain = run_vxp("voxelize " + spot.string() + " -o " + out.string() + " --level 5");
  ASSERT_EQ(plain.exit_code, 0) << plain.out;
  EXPECT_EQ(read_voxel_vdb(out).albedo->activeVoxelCount(), 0u);
}

}  // namespace
}  // namespace vxp::test
