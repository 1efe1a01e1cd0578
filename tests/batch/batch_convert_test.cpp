// `vxp convert IN... -o DIR/ -j N` as a user runs it: the manifest, failures that do not stop the batch,
// up-to-date packages skipped, deterministic packages, and a killed batch that leaves no broken package.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "test_support.h"
#include "tools/proxy/enclosing_proxy.h"
#include "vxp/formats/package_reader.h"

namespace {

namespace fs = std::filesystem;

using vxp::test::CommandResult;

CommandResult vxp_run(const std::string& args) { return vxp::test::run_command(std::string(VXP_BINARY) + " " + args); }

// A UV sphere as OBJ text: `rings` x `segments` quads split into triangles.
void write_sphere_obj(const fs::path& path, double radius, int rings, int segments) {
  std::ofstream out(path);
  const double pi = std::acos(-1.0);
  for (int i = 0; i <= rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const double theta = pi * i / rings, phi = 2 * pi * j / segments;
      out << "v " << radius * std::sin(theta) * std::cos(phi) << " " << radius * std::sin(theta) * std::sin(phi) << " "
          << radius * std::cos(theta) << "\n";
    }
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const int a = i * segments + j + 1, b = i * segments + (j + 1) % segments + 1;
      const int c = b + segments, d = a + segments;
      out << "f " << a << " " << b << " " << c << "\nf " << a << " " << c << " " << d << "\n";
    }
}

// "meshK.obj", built in steps: GCC 12's -Wrestrict misfires on "literal" + std::string (PR105329).
std::string mesh_name(int k) {
  std::string name = "mesh";
  name += std::to_string(k);
  name += ".obj";
  return name;
}

// `count` different spheres named mesh0.obj ... in `folder`; returns their paths as one argument string.
std::string write_meshes(const fs::path& folder, int count) {
  std::string args;
  for (int k = 0; k < count; ++k) {
    const fs::path path = folder / mesh_name(k);
    write_sphere_obj(path, 1.0 + 0.1 * k, 8 + k, 12 + 2 * k);
    args += ' ';
    args += path.string();
  }
  return args;
}

// A face that names a vertex the file does not have.
fs::path write_broken_obj(const fs::path& folder) {
  const fs::path path = folder / "broken.obj";
  std::ofstream(path) << "v 0 0 0\nv 1 0 0\nf 1 2 7\n";
  return path;
}

const std::string kParameters = " --level 6 --proxy-level 4 -q";

std::map<std::string, nlohmann::json> manifest_by_input_name(const fs::path& outdir) {
  std::map<std::string, nlohmann::json> items;
  std::ifstream in(outdir / "manifest.jsonl");
  for (std::string line; std::getline(in, line);) {
    const nlohmann::json item = nlohmann::json::parse(line);
    items[fs::path(item["input"].get<std::string>()).filename().string()] = item;
  }
  return items;
}

// The package opens and every section reads back with its checksum.
bool package_verifies(const fs::path& package) {
  try {
    const vxp::PackageReader reader(package);
    for (const vxp::SectionInfo& section : reader.sections()) reader.read(section);
    return !reader.sections().empty();
  } catch (const std::exception& e) {
    ADD_FAILURE() << e.what();
    return false;
  }
}

std::vector<fs::path> files_in(const fs::path& folder, const std::string& suffix) {
  std::vector<fs::path> out;
  for (const auto& entry : fs::directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    if (name.size() >= suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
      out.push_back(entry.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

TEST(BatchConvert, ABrokenInputFailsTheBatchWithCode2AndTheOthersAreConverted) {
  const fs::path dir = vxp::test::scratch_dir();
  const std::string meshes = write_meshes(dir, 3);
  const fs::path broken = write_broken_obj(dir);
  const CommandResult run =
      vxp_run("convert" + meshes + " " + broken.string() + " -o " + (dir / "out/").string() + " -j 2" + kParameters);
  EXPECT_EQ(run.exit_code, 2) << run.err;
  const auto items = manifest_by_input_name(dir / "out");
  ASSERT_EQ(items.size(), 4u);
  for (int k = 0; k < 3; ++k) {
    const nlohmann::json& item = items.at(mesh_name(k));
    EXPECT_EQ(item["status"], "done") << item.dump();
    EXPECT_GT(item["seconds"].get<double>(), 0.0);
    EXPECT_GT(item["peak_rss_bytes"].get<std::uint64_t>(), 0u);
    EXPECT_TRUE(package_verifies(item["output"].get<std::string>())) << item.dump();
  }
  const nlohmann::json& failed = items.at("broken.obj");
  EXPECT_EQ(failed["status"], "failed");
  // The manifest says why: the file and the element.
  EXPECT_NE(failed["error"].get<std::string>().find(broken.string()), std::string::npos) << failed.dump();
  EXPECT_NE(failed["error"].get<std::string>().find("face 1"), std::string::npos) << failed.dump();
  EXPECT_FALSE(fs::exists(dir / "out" / "broken.vxp"));
  EXPECT_NE(run.err.find("broken.obj"), std::string::npos) << run.err;
}

TEST(BatchConvert, JsonPrintsTheSummaryDocument) {
  const fs::path dir = vxp::test::scratch_dir();
  const std::string meshes = write_meshes(dir, 2);
  const CommandResult run = vxp_run("convert" + meshes + " -o " + (dir / "out").string() + "/ --json" + kParameters);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json summary = nlohmann::json::parse(run.out);
  EXPECT_EQ(summary["counts"]["done"], 2);
  EXPECT_EQ(summary["counts"]["failed"], 0);
  EXPECT_EQ(summary["items"].size(), 2u);
  EXPECT_EQ(summary["manifest"], (dir / "out" / "manifest.jsonl").string());
}

TEST(BatchConvert, ARerunSkipsUpToDatePackagesAndRedoesAChangedInput) {
  const fs::path dir = vxp::test::scratch_dir();
  const std::string meshes = write_meshes(dir, 3);
  const std::string command = "convert" + meshes + " -o " + (dir / "out/").string() + kParameters;
  ASSERT_EQ(vxp_run(command).exit_code, 0);
  const auto first_time = fs::last_write_time(dir / "out" / "mesh0.vxp");

  std::ofstream(dir / "mesh1.obj", std::ios::app) << "# edited\n";  // new content, same geometry
  ASSERT_EQ(vxp_run(command).exit_code, 0);
  const auto items = manifest_by_input_name(dir / "out");
  EXPECT_EQ(items.at("mesh0.obj")["status"], "skipped");
  EXPECT_EQ(items.at("mesh1.obj")["status"], "done");
  EXPECT_EQ(items.at("mesh2.obj")["status"], "skipped");
  EXPECT_EQ(fs::last_write_time(dir / "out" / "mesh0.vxp"), first_time);

  // Other parameters: every package is made again.
  ASSERT_EQ(vxp_run(command + " --proxy-triangles 500").exit_code, 0);
  for (const auto& [name, item] : manifest_by_input_name(dir / "out")) EXPECT_EQ(item["status"], "done") << name;
}

TEST(BatchConvert, ADamagedPackageIsNotUpToDate) {
  const fs::path dir = vxp::test::scratch_dir();
  const std::string meshes = write_meshes(dir, 1);
  const std::string command = "convert" + meshes + " -o " + (dir / "out/").string() + kParameters;
  ASSERT_EQ(vxp_run(command).exit_code, 0);
  fs::resize_file(dir / "out" / "mesh0.vxp", 100);
  ASSERT_EQ(vxp_run(command).exit_code, 0);
  EXPECT_EQ(manifest_by_input_name(dir / "out").at("mesh0.obj")["status"], "done");
  EXPECT_TRUE(package_verifies(dir / "out" / "mesh0.vxp"));
}

TEST(BatchConvert, TwoJobsGiveTheSameBytesAsOne) {
  const fs::path dir = vxp::test::scratch_dir();
  const std::string meshes = write_meshes(dir, 4);
  ASSERT_EQ(vxp_run("convert" + meshes + " -o " + (dir / "one/").string() + " -j 1" + kParameters).exit_code, 0);
  ASSERT_EQ(vxp_run("convert" + meshes + " -o " + (dir / "two/").string() + " -j 2" + kParameters).exit_code, 0);
  const auto packages = files_in(dir / "one", ".vxp");
  ASSERT_EQ(packages.size(), 4u);
  for (const fs::path& package : packages) {
    const auto a = vxp::test::read_file(package);
    const auto b = vxp::test::read_file(dir / "two" / package.filename());
    EXPECT_TRUE(a == b) << package.filename() << " differs between -j 1 and -j 2";
  }
}

// Determinism across thread counts, through the command line (a finer sphere, so that a level spans many tiles).
TEST(BatchConvert, OneTwoAndFourThreadsWriteTheSamePackageBytes) {
  const fs::path dir = vxp::test::scratch_dir();
  write_sphere_obj(dir / "sphere.obj", 1.0, 64, 96);
  std::vector<std::vector<std::byte>> packages;
  for (const char* threads : {"1", "2", "4"}) {
    const fs::path out = dir / (std::string("t") + threads + ".vxp");
    const CommandResult run = vxp_run("convert " + (dir / "sphere.obj").string() + " -o " + out.string() +
                                      " --level 8 -q --threads " + threads);
    ASSERT_EQ(run.exit_code, 0) << run.err;
    packages.push_back(vxp::test::read_file(out));
  }
  EXPECT_TRUE(packages[1] == packages[0]) << "--threads 2 differs from --threads 1";
  EXPECT_TRUE(packages[2] == packages[0]) << "--threads 4 differs from --threads 1";
}

TEST(BatchConvert, TwoInputsWithTheSameStemAreAUsageError) {
  const fs::path dir = vxp::test::scratch_dir();
  fs::create_directories(dir / "a");
  fs::create_directories(dir / "b");
  write_sphere_obj(dir / "a" / "mesh.obj", 1, 8, 12);
  write_sphere_obj(dir / "b" / "mesh.obj", 1, 8, 12);
  const CommandResult run = vxp_run("convert " + (dir / "a" / "mesh.obj").string() + " " +
                                    (dir / "b" / "mesh.obj").string() + " -o " + (dir / "out/").string() + kParameters);
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("would both write"), std::string::npos) << run.err;
}

TEST(BatchConvert, AManifestOfInputsGivesEachItsOwnParameters) {
  const fs::path dir = vxp::test::scratch_dir();
  write_meshes(dir, 2);
  std::ofstream(dir / "work.jsonl")
      << R"({"input": "mesh0.obj", "parameters": {"level": 5, "proxy_level": 4, "proxy_adaptivity": 0}})"
      << "\n"
      << R"({"input": "mesh1.obj", "output": "other/name.vxp"})"
      << "\n";
  const CommandResult run = vxp_run("convert " + (dir / "work.jsonl").string() + " -o " + (dir / "out/").string() +
                                    " --level 6 --proxy-level 4 --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json summary = nlohmann::json::parse(run.out);
  EXPECT_EQ(summary["items"][0]["parameters"]["level"], 5);
  EXPECT_EQ(summary["items"][1]["parameters"]["level"], 6);
  EXPECT_EQ(summary["items"][0]["parameters"]["proxy_adaptivity"], 0.0);
  EXPECT_EQ(summary["items"][1]["parameters"]["proxy_adaptivity"], vxp::ProxyOptions{}.mesh_adaptivity);
  EXPECT_TRUE(package_verifies(dir / "out" / "mesh0.vxp"));
  EXPECT_TRUE(package_verifies(dir / "other" / "name.vxp"));
  // A parameter out of its range is refused up front, naming the item and the field.
  std::ofstream(dir / "bad.jsonl") << R"({"input": "mesh0.obj", "parameters": {"level": 5, "proxy_adaptivity": 2}})"
                                   << "\n";
  const CommandResult bad = vxp_run("convert " + (dir / "bad.jsonl").string() + " -o " + (dir / "out2/").string());
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("parameters.proxy_adaptivity"), std::string::npos) << bad.err;
}

TEST(BatchConvert, AKilledBatchLeavesNoPartialPackageAndARerunFinishesIt) {
  const fs::path dir = vxp::test::scratch_dir();
  const fs::path out = dir / "out";
  const std::string meshes = write_meshes(dir, 8);
  // Slower conversions (level 7), so that the kill lands while packages are being written.
  const std::string command =
      std::string(VXP_BINARY) + " convert" + meshes + " -o " + out.string() + "/ -j 2 --level 7 --proxy-level 4 -q";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", ("exec " + command).c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Kill the batch (SIGKILL: no clean-up of its own) once the first package is complete.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline && !fs::exists(out / "results" / "000000.json"))
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  while (std::chrono::steady_clock::now() < deadline && files_in(out, ".vxp").empty())
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the batch ended before it was killed";
  // Its conversions die with it (SIGTERM from the kernel): give them a moment.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));

  const auto packages = files_in(out, ".vxp");
  EXPECT_GE(packages.size(), 1u);
  EXPECT_LT(packages.size(), 8u) << "every conversion finished before the kill: the test proves nothing";
  for (const fs::path& package : packages) EXPECT_TRUE(package_verifies(package)) << package;

  const CommandResult rerun = vxp_run(command.substr(std::string(VXP_BINARY).size() + 1));
  ASSERT_EQ(rerun.exit_code, 0) << rerun.err;
  std::size_t skipped = 0;
  for (const auto& [name, item] : manifest_by_input_name(out)) {
    EXPECT_TRUE(item["status"] == "done" || item["status"] == "skipped") << item.dump();
    skipped += item["status"] == "skipped";
  }
  EXPECT_EQ(skipped, packages.size());
  EXPECT_EQ(files_in(out, ".vxp").size(), 8u);
  for (const fs::path& package : files_in(out, ".vxp")) EXPECT_TRUE(package_verifies(package)) << package;
  for (const auto& entry : fs::directory_iterator(out))
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos)
        << entry.path() << ": a temporary left behind after the rerun";
}
