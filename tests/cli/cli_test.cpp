// The `vxp` binary as a user runs it: help, exit codes, messages.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstring>
#include <fstream>

#include <nlohmann/json.hpp>

#include "test_support.h"
#include "vxp/formats/package_layout.h"

namespace {

using vxp::test::CommandResult;

CommandResult vxp_run(const std::string& args) { return vxp::test::run_command(std::string(VXP_BINARY) + " " + args); }

const char* kSubcommands[] = {"voxelize",    "build-svo",      "extract-lod-points",
                              "bake-lookup", "simplify-proxy", "convert",
                              "inspect",     "render",         "bench"};

}  // namespace

TEST(Cli, HelpListsEverySubcommand) {
  const CommandResult run = vxp_run("--help");
  EXPECT_EQ(run.exit_code, 0);
  for (const char* sub : kSubcommands) EXPECT_NE(run.out.find(sub), std::string::npos) << sub;
}

TEST(Cli, EverySubcommandHasHelp) {
  for (const char* sub : kSubcommands) {
    const CommandResult run = vxp_run(std::string(sub) + " --help");
    EXPECT_EQ(run.exit_code, 0) << sub;
    EXPECT_NE(run.out.find(sub), std::string::npos) << sub << ": " << run.out;
  }
}

TEST(Cli, NoSubcommandOrAnUnknownOptionIsAUsageError) {
  EXPECT_EQ(vxp_run("").exit_code, 1);
  EXPECT_EQ(vxp_run("inspect --no-such-flag x.vxp").exit_code, 1);
  EXPECT_EQ(vxp_run("frobnicate").exit_code, 1);
}

TEST(Cli, AMissingPackageIsBadInputNamingTheFile) {
  const CommandResult run = vxp_run("inspect /nonexistent/nothing.vxp");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("/nonexistent/nothing.vxp"), std::string::npos) << run.err;
}

TEST(Cli, InspectShowsSectionsLevelsAndTransform) {
  const auto path = vxp::test::scratch_dir() / "sphere.vxp";
  vxp::test::write_sphere_package(path);
  const CommandResult text = vxp_run("inspect " + path.string());
  ASSERT_EQ(text.exit_code, 0) << text.err;
  for (const char* expected : {"lod_points", "page_directory", "lookup_pages", "proxy_mesh", "finest level 5",
                               "bytes/voxel", "analytic sphere"})
    EXPECT_NE(text.out.find(expected), std::string::npos) << expected << "\n" << text.out;

  const CommandResult json = vxp_run("inspect --json " + path.string());
  ASSERT_EQ(json.exit_code, 0) << json.err;
  const auto summary = nlohmann::json::parse(json.out);
  EXPECT_EQ(summary["format"]["major"], vxp::pkg::kFormatMajor);
  ASSERT_EQ(summary["levels"].size(), 3u);
  EXPECT_EQ(summary["levels"][2]["voxels"], vxp::test::sphere_points(5).size());
  EXPECT_GT(summary["levels"][2]["bytes_per_voxel"]["total"].get<double>(), 0.0);
  EXPECT_EQ(summary["metadata"]["grid"]["voxel_size"], 0.25);
  EXPECT_DOUBLE_EQ(summary["bytes_per_finest_voxel"].get<double>(),
                   summary["file_bytes"].get<double>() / double(vxp::test::sphere_points(5).size()));
}

TEST(Cli, VerifyPassesAGoodPackageAndExits2NamingTheDamagedSection) {
  const auto dir = vxp::test::scratch_dir();
  vxp::test::write_sphere_package(dir / "good.vxp");
  const CommandResult good = vxp_run("inspect --verify " + (dir / "good.vxp").string());
  EXPECT_EQ(good.exit_code, 0) << good.err;
  EXPECT_NE(good.out.find("verified"), std::string::npos);

  auto bytes = vxp::test::read_file(dir / "good.vxp");
  // Flip a bit in the middle of the last section before the TOC (lookup_pages of the finest level).
  vxp::pkg::Header header;
  std::memcpy(&header, bytes.data(), sizeof header);
  bytes[header.toc_offset - 200] ^= std::byte{0x10};
  vxp::test::write_file(dir / "bad.vxp", bytes);
  const CommandResult bad = vxp_run("inspect --verify " + (dir / "bad.vxp").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find((dir / "bad.vxp").string()), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("lookup_pages[5]"), std::string::npos) << bad.err;
}

TEST(Cli, BenchWithoutAReferenceMeshIsAUsageError) {
  const CommandResult run = vxp_run("bench x.vxp");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("--reference"), std::string::npos) << run.err;
}

TEST(Cli, BenchOfAMissingPackageIsBadInputNamingIt) {
  const CommandResult run = vxp_run("bench no-such-package.vxp --reference no-such-mesh.obj --quick");
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_NE(run.err.find("no-such-package.vxp"), std::string::npos) << run.err;
}

namespace {
// A closed box mesh of 12 triangles, written as OBJ.
std::filesystem::path write_box_obj(const std::filesystem::path& dir) {
  const auto path = dir / "box.obj";
  std::ofstream out(path);
  out << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\nv 1 1 1\n"
         "f 1 3 2\nf 2 3 4\nf 5 6 7\nf 6 8 7\nf 1 2 5\nf 2 6 5\nf 3 7 4\nf 4 7 8\nf 1 5 3\nf 3 5 7\nf 2 4 6\nf 4 8 6\n";
  return path;
}
}  // namespace

TEST(Cli, ConvertWritesAPackageThatVerifiesAndReportsItsFigures) {
  const auto dir = vxp::test::scratch_dir();
  const auto mesh = write_box_obj(dir);
  const CommandResult run =
      vxp_run("convert --json " + mesh.string() + " -o " + (dir / "box.vxp").string() + " --level 5");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto result = nlohmann::json::parse(run.out);
  EXPECT_GT(result["voxels"].get<std::uint64_t>(), 0u);
  EXPECT_GT(result["bytes_per_finest_voxel"].get<double>(), 0.0);
  std::vector<std::string> stages;
  for (const auto& s : result["stages"]) stages.push_back(s["stage"]);
  EXPECT_EQ(stages, (std::vector<std::string>{"import", "voxelize", "octree", "build-svo", "extract-lod-points",
                                              "bake-lookup", "simplify-proxy"}));
  EXPECT_EQ(vxp_run("inspect --verify " + (dir / "box.vxp").string()).exit_code, 0);
}

TEST(Cli, TheStagesRunOneByOneMakeAPackageThatVerifies) {
  const auto dir = vxp::test::scratch_dir();
  const auto mesh = write_box_obj(dir);
  const std::string vdb = (dir / "box.vdb").string(), package = (dir / "box.vxp").string();
  ASSERT_EQ(vxp_run("voxelize " + mesh.string() + " -o " + vdb + " --level 5").exit_code, 0);
  ASSERT_EQ(vxp_run("build-svo " + vdb + " -o " + package).exit_code, 0);
  ASSERT_EQ(vxp_run("extract-lod-points " + vdb + " -o " + package + " --codec none").exit_code, 0);
  const CommandResult bake = vxp_run("bake-lookup " + package + " --page-size 32x32x16");
  ASSERT_EQ(bake.exit_code, 0) << bake.err;
  EXPECT_EQ(vxp_run("simplify-proxy " + package + " --proxy-adaptivity 1.5").exit_code, 1);
  const CommandResult proxy =
      vxp_run("simplify-proxy " + package + " --proxy-level 4 --proxy-triangles 100 --proxy-adaptivity 0");
  ASSERT_EQ(proxy.exit_code, 0) << proxy.err;
  ASSERT_EQ(vxp_run("inspect " + package + " --extract proxy -o " + (dir / "proxy.obj").string()).exit_code, 0);
  EXPECT_TRUE(std::filesystem::file_size(dir / "proxy.obj") > 0);
  EXPECT_EQ(vxp_run("inspect --verify " + package).exit_code, 0);
  // The options given are the ones the package records.
  const auto metadata = dir / "metadata.json";
  ASSERT_EQ(vxp_run("inspect " + package + " --extract metadata -o " + metadata.string()).exit_code, 0);
  const auto record = nlohmann::json::parse(std::ifstream(metadata))["stages"]["simplify-proxy"];
  EXPECT_EQ(record["parameters"]["proxy_level"], 4);
  EXPECT_EQ(record["parameters"]["mesh_adaptivity"], 0.0);
  EXPECT_EQ(record["result"]["mesh_adaptivity"], 0.0);
}

TEST(Cli, StageErrorsHaveTheirExitCodes) {
  const auto dir = vxp::test::scratch_dir();
  const auto mesh = write_box_obj(dir);
  // A page shape that is not one Morton run: usage.
  EXPECT_EQ(vxp_run("convert " + mesh.string() + " -o " + (dir / "x.vxp").string() + " --level 4 --page-size 8x8x32")
                .exit_code,
            1);
  EXPECT_EQ(
      vxp_run("convert " + mesh.string() + " -o " + (dir / "x.vxp").string() + " --level 4 --page-size big").exit_code,
      1);
  EXPECT_FALSE(std::filesystem::exists(dir / "x.vxp"));
  // A missing input: bad input naming it.
  const CommandResult missing = vxp_run("build-svo " + (dir / "none.vdb").string() + " -o " + (dir / "x.vxp").string());
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("none.vdb"), std::string::npos) << missing.err;
}
