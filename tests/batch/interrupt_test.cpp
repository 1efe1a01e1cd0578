// Ctrl-C (SIGINT) during a conversion, sent as a real signal to the running vxp: no package and no temporary file is
// left behind, the process ends by the signal (a shell reads its status as 130), and an interrupted batch stops its
// conversions and is finished by a rerun.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "test_support.h"
#include "vxp/formats/package_reader.h"

namespace {

namespace fs = std::filesystem;

// A finely tessellated UV sphere: a conversion of it at level 10 takes seconds.
void write_sphere_obj(const fs::path& path, int rings, int segments) {
  std::ofstream out(path);
  const double pi = std::acos(-1.0);
  for (int i = 0; i <= rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const double theta = pi * i / rings, phi = 2 * pi * j / segments;
      out << "v " << std::sin(theta) * std::cos(phi) << " " << std::sin(theta) * std::sin(phi) << " " << std::cos(theta)
          << "\n";
    }
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const int a = i * segments + j + 1, b = i * segments + (j + 1) % segments + 1;
      out << "f " << a << " " << b << " " << b + segments << "\nf " << a << " " << b + segments << " " << a + segments
          << "\n";
    }
}

pid_t start(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

// CPU seconds the process has used so far (user + system), from /proc; -1 once it has ended.
double cpu_seconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(in, line)) return -1;
  std::istringstream fields(line.substr(line.rfind(')') + 2));
  std::string field;
  unsigned long utime = 0, stime = 0;
  for (int i = 3; i <= 15 && fields >> field; ++i) {
    if (i == 3 && field == "Z") return -1;
    if (i == 14) utime = std::stoul(field);
    if (i == 15) stime = std::stoul(field);
  }
  return double(utime + stime) / double(::sysconf(_SC_CLK_TCK));
}

// Waits until `pid` has worked `seconds` of CPU (it is then past import, in the middle of the work), or ended.
bool wait_until_busy(pid_t pid, double seconds) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline) {
    const double cpu = cpu_seconds(pid);
    if (cpu < 0) return false;
    if (cpu >= seconds) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

std::vector<std::string> temporaries_in(const fs::path& folder) {
  std::vector<std::string> out;
  for (const auto& entry : fs::recursive_directory_iterator(folder))
    if (entry.path().filename().string().find(".tmp-") != std::string::npos) out.push_back(entry.path());
  return out;
}

}  // namespace

TEST(Interrupt, SigintDuringAConversionLeavesNoFileAndEndsTheProcessBySigint) {
  const fs::path dir = vxp::test::scratch_dir();
  write_sphere_obj(dir / "sphere.obj", 200, 400);
  const fs::path out = dir / "sphere.vxp";
  // The conversion must still be running when the signal comes: a level up if it was too quick.
  for (int level = 10; level <= 13; ++level) {
    const pid_t pid = start({VXP_BINARY, "convert", (dir / "sphere.obj").string(), "-o", out.string(), "--level",
                             std::to_string(level), "-q"});
    ASSERT_GT(pid, 0);
    const bool busy = wait_until_busy(pid, 0.4);
    if (busy) ::kill(pid, SIGINT);
    int status = 0;
    ::waitpid(pid, &status, 0);
    if (!busy && WIFEXITED(status) && WEXITSTATUS(status) == 0) {
      fs::remove(out);
      continue;  // finished before it could be interrupted
    }
    ASSERT_TRUE(busy) << "vxp ended early with status " << status;
    ASSERT_TRUE(WIFSIGNALED(status)) << "exit status " << WEXITSTATUS(status);
    EXPECT_EQ(WTERMSIG(status), SIGINT);
    EXPECT_FALSE(fs::exists(out));
    EXPECT_EQ(temporaries_in(dir), std::vector<std::string>{});
    return;
  }
  FAIL() << "every conversion finished before the signal: the test proves nothing";
}

TEST(Interrupt, AShellSeesStatus130) {
  const fs::path dir = vxp::test::scratch_dir();
  write_sphere_obj(dir / "sphere.obj", 200, 400);
  // sh runs vxp as its child; the signal goes to vxp alone, as Ctrl-C's does to the foreground program.
  const std::string script = std::string("\"") + VXP_BINARY + "\" convert \"" + (dir / "sphere.obj").string() +
                             "\" -o \"" + (dir / "s.vxp").string() + "\" --level 12 -q; echo \"status $?\" > \"" +
                             (dir / "status").string() + "\"";
  const pid_t shell = start({"/bin/sh", "-c", script});
  ASSERT_GT(shell, 0);
  // vxp is the shell's only child.
  pid_t child = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (child == 0 && std::chrono::steady_clock::now() < deadline) {
    std::ifstream children("/proc/" + std::to_string(shell) + "/task/" + std::to_string(shell) + "/children");
    if (!(children >> child)) child = 0;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_GT(child, 0);
  ASSERT_TRUE(wait_until_busy(child, 0.4));
  ::kill(child, SIGINT);
  int status = 0;
  ::waitpid(shell, &status, 0);
  std::ifstream in(dir / "status");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "status 130");
  EXPECT_FALSE(fs::exists(dir / "s.vxp"));
  EXPECT_EQ(temporaries_in(dir), std::vector<std::string>{});
}

TEST(Interrupt, AnInterruptedBatchStopsItsConversionsAndARerunFinishesIt) {
  const fs::path dir = vxp::test::scratch_dir();
  std::vector<std::string> args = {VXP_BINARY, "convert"};
  for (int k = 0; k < 3; ++k) {
    const fs::path mesh = dir / ("mesh" + std::to_string(k) + ".obj");
    write_sphere_obj(mesh, 120 + 10 * k, 240);
    args.push_back(mesh.string());
  }
  const fs::path out = dir / "out";
  for (const char* a : {"-o", "", "-j", "1", "--level", "10", "--proxy-level", "4", "-q"}) args.push_back(a);
  args[args.size() - 8] = out.string() + "/";
  const pid_t pid = start(args);
  ASSERT_GT(pid, 0);
  // The first item has started (its result file says running) and worked a while.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline && !fs::exists(out / "results" / "000000.json"))
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "exit status " << WEXITSTATUS(status);
  EXPECT_EQ(WTERMSIG(status), SIGINT);
  EXPECT_EQ(temporaries_in(out), std::vector<std::string>{});
  std::size_t interrupted = 0;
  std::ifstream manifest(out / "manifest.jsonl");
  for (std::string line; std::getline(manifest, line);) {
    const nlohmann::json item = nlohmann::json::parse(line);
    EXPECT_NE(item["status"], "running") << line;
    EXPECT_NE(item["status"], "failed") << line << ": an interrupted conversion is not a failed one";
    if (item["status"] == "interrupted") {
      EXPECT_NE(item["error"].get<std::string>().find("interrupted"), std::string::npos) << line;
      ++interrupted;
    }
  }
  EXPECT_GE(interrupted, 1u);

  std::vector<std::string> rerun = args;
  std::string command;
  for (const auto& a : rerun) command += "'" + a + "' ";
  const vxp::test::CommandResult result = vxp::test::run_command(command);
  ASSERT_EQ(result.exit_code, 0) << result.err;
  for (int k = 0; k < 3; ++k) {
    const vxp::PackageReader reader(out / ("mesh" + std::to_string(k) + ".vxp"));
    for (const vxp::SectionInfo& section : reader.sections()) reader.read(section);
  }
}
