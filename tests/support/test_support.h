// Shared by the tests: scratch folders and a small but complete package built from an analytic sphere.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "vxp/formats/lod_points.h"
#include "vxp/formats/package_layout.h"

namespace vxp::test {

// A fresh empty folder for the running test (removed at the start of the next run of the same test).
std::filesystem::path scratch_dir();

// The points of a level for a sphere of radius 0.8 centred in [-1,1]^3: every cell whose box the sphere
// surface crosses (computed exactly: nearest and farthest box point to the centre), in Morton order,
// with the analytic normal, a spherical uv and a colour from the normal.
std::vector<Point> sphere_points(std::uint32_t level);

struct SamplePackageOptions {
  std::uint32_t finest_level = 5;
  std::uint32_t coarsest_level = 3;
  std::uint32_t page_size = 8;
  pkg::Codec codec = pkg::Codec::zstd;
};
// Writes a package (grid: a cube of side 8 with its minimum corner at (10, 20, 30)) with metadata, proxy (a cube), and
// for each level lod_points, page_directory and lookup_pages built from sphere_points(). Returns the finest level's
// point count.
std::uint64_t write_sphere_package(const std::filesystem::path& path, const SamplePackageOptions& options = {});

// The bytes of a string (section payloads in tests).
std::vector<std::byte> bytes_of(std::string_view text);

// What a command printed and how it ended (the tests that run the vxp binary).
struct CommandResult {
  int exit_code;    // the exit status, or 128 + signal when it was killed
  std::string out;  // stdout
  std::string err;  // stderr
};
// Runs `command` through the shell, capturing stdout through a pipe and stderr through a temporary file
// unique to this process and call.
CommandResult run_command(const std::string& command);

std::vector<std::byte> read_file(const std::filesystem::path& path);
void write_file(const std::filesystem::path& path, const std::vector<std::byte>& bytes);

}  // namespace vxp::test
