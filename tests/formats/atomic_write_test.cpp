// A writer killed at any moment leaves the previous package, or none, under the target name.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <random>
#include <thread>

#include "test_support.h"
#include "vxp/formats/error.h"
#include "vxp/formats/package_reader.h"
#include "vxp/formats/package_writer.h"

using namespace vxp;

namespace {

// Writes a package of `sections` sections of 512 KiB each, every byte = `fill`.
void write_big_package(const std::filesystem::path& path, int sections, std::uint8_t fill) {
  PackageWriter writer(path);
  std::vector<std::byte> raw(512 * 1024, std::byte{fill});
  for (int i = 0; i < sections; ++i)
    writer.add(i % 2 ? pkg::SectionKind::svo_nodes : pkg::SectionKind::lod_points, static_cast<std::uint32_t>(i / 2),
               raw, {.codec = pkg::Codec::none});
  writer.commit();
}

// The package's content tag (the fill byte) after checking every section; -1 if there is no file.
int package_fill(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) return -1;
  const PackageReader reader(path);
  int fill = -2;
  for (const auto& s : reader.sections()) {
    auto bytes = reader.read(s);
    fill = static_cast<int>(bytes[0]);
  }
  return fill;
}

}  // namespace

TEST(AtomicWrite, AKilledWriterLeavesTheOldPackageOrTheNewOneNeverAHalfOne) {
  const auto dir = test::scratch_dir();
  const auto target = dir / "pkg.vxp";
  std::mt19937 rng(11);
  int interrupted = 0, completed = 0;
  for (int round = 0; round < 12; ++round) {
    const bool with_old = round % 3 != 0;
    std::filesystem::remove(target);
    if (with_old) write_big_package(target, 4, 0xAA);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      try {
        write_big_package(target, 24, 0xBB);  // ~12 MiB: long enough to be killed midway
      } catch (...) {
        ::_exit(3);
      }
      ::_exit(0);
    }
    std::this_thread::sleep_for(std::chrono::microseconds(rng() % 60000));
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    const int fill = package_fill(target);  // throws (fails the test) on a half-written package
    (fill == 0xBB ? completed : interrupted) += 1;
    EXPECT_TRUE(fill == 0xBB || (with_old ? fill == 0xAA : fill == -1)) << "round " << round << ": fill " << fill;
  }
  // Some kill must have landed before the commit, or the test did not exercise an interruption.
  EXPECT_GT(interrupted, 0) << completed << " writes completed before the kill";
}

TEST(AtomicWrite, AWriterDestroyedWithoutCommitLeavesNothing) {
  const auto dir = test::scratch_dir();
  {
    PackageWriter writer(dir / "never.vxp");
    writer.add(pkg::SectionKind::lod_points, 1, std::vector<std::byte>(100), {});
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "never.vxp"));
  EXPECT_TRUE(std::filesystem::is_empty(dir)) << "the temporary file was left behind";
}

TEST(AtomicWrite, AnUnwritableFolderIsAnEnvironmentErrorNamingTheTarget) {
  if (::geteuid() == 0) {
    // root writes anywhere; a folder that does not exist is refused the same way.
    try {
      PackageWriter writer("/nonexistent-folder/x.vxp");
      FAIL();
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::environment);
      EXPECT_NE(std::string(e.what()).find("/nonexistent-folder/x.vxp"), std::string::npos);
    }
    return;
  }
  const auto dir = test::scratch_dir() / "ro";
  std::filesystem::create_directories(dir);
  std::filesystem::permissions(dir, std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec);
  EXPECT_THROW(PackageWriter(dir / "x.vxp"), Error);
  std::filesystem::permissions(dir, std::filesystem::perms::owner_all);
}
