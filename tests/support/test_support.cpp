#include "test_support.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>

#include <glm/geometric.hpp>

#include "vxp/formats/lod_points_codec.h"
#include "vxp/formats/lookup_pages.h"
#include "vxp/formats/metadata.h"
#include "vxp/formats/package_writer.h"
#include "vxp/formats/proxy_mesh.h"

namespace vxp::test {

CommandResult run_command(const std::string& command) {
  static std::atomic<int> counter{0};
  const auto err_file = std::filesystem::temp_directory_path() /
                        ("vxp-test-stderr-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  CommandResult run{};
  FILE* pipe = ::popen((command + " 2>" + err_file.string()).c_str(), "r");
  if (pipe == nullptr) return {-1, "", "popen failed"};
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) run.out.append(buf.data(), n);
  const int status = ::pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  std::ifstream in(err_file);
  run.err.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  std::filesystem::remove(err_file);
  return run;
}

std::filesystem::path scratch_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  auto dir = std::filesystem::temp_directory_path() / "vxp-tests" /
             (std::string(info->test_suite_name()) + "." + info->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::vector<Point> sphere_points(std::uint32_t level) {
  const double radius = 0.8;
  const std::uint32_t n = 1u << level;
  const double cell = 2.0 / n;
  std::vector<std::pair<std::uint64_t, Point>> points;
  for (std::uint32_t z = 0; z < n; ++z)
    for (std::uint32_t y = 0; y < n; ++y)
      for (std::uint32_t x = 0; x < n; ++x) {
        const double lo[3] = {-1 + x * cell, -1 + y * cell, -1 + z * cell};
        double near2 = 0, far2 = 0;
        for (int a = 0; a < 3; ++a) {
          const double l = lo[a], h = lo[a] + cell;
          const double nearest = std::clamp(0.0, l, h);
          const double farthest = std::abs(l) > std::abs(h) ? l : h;
          near2 += nearest * nearest;
          far2 += farthest * farthest;
        }
        if (near2 > radius * radius || far2 < radius * radius) continue;
        Point p;
        p.cell = {x, y, z};
        glm::dvec3 c(lo[0] + cell / 2, lo[1] + cell / 2, lo[2] + cell / 2);
        glm::dvec3 normal = glm::length(c) > 0 ? c / glm::length(c) : glm::dvec3(0, 0, 1);
        p.normal = glm::vec3(normal);
        p.uv = {float(std::atan2(normal.y, normal.x) / (2 * M_PI) + 0.5), float(std::acos(normal.z) / M_PI)};
        p.srgba = {std::uint8_t(127.5 + 127 * normal.x), std::uint8_t(127.5 + 127 * normal.y),
                   std::uint8_t(127.5 + 127 * normal.z), 255};
        p.material = static_cast<std::uint16_t>(z % 2);
        points.emplace_back(morton_code(x, y, z), p);
      }
  std::sort(points.begin(), points.end(), [](auto& a, auto& b) { return a.first < b.first; });
  std::vector<Point> out;
  for (auto& [key, p] : points) out.push_back(p);
  return out;
}

std::uint64_t write_sphere_package(const std::filesystem::path& path, const SamplePackageOptions& options) {
  PackageWriter writer(path);
  Metadata metadata;
  metadata.source_file = "analytic sphere r=0.8";
  // The grid is a cube of side 8 at (10, 20, 30), so that tests see the object transform at work.
  metadata.bounds_min = {14 - 3.2, 24 - 3.2, 34 - 3.2};
  metadata.bounds_max = {14 + 3.2, 24 + 3.2, 34 + 3.2};
  metadata.grid.finest_level = options.finest_level;
  metadata.grid.origin = {10, 20, 30};
  metadata.grid.voxel_size = 8.0 / (1u << options.finest_level);
  metadata.stages["test"] = {{"version", "1"}, {"parameters", {{"radius", 0.8}}}};
  write_metadata(writer, metadata);

  ProxyMesh cube;
  for (int i = 0; i < 8; ++i) cube.positions.push_back({i & 1 ? 1.f : -1.f, i & 2 ? 1.f : -1.f, i & 4 ? 1.f : -1.f});
  cube.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                    {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  writer.add(pkg::SectionKind::proxy_mesh, pkg::kNoLevel, encode_proxy_mesh(cube),
             {.codec = options.codec, .item_count = cube.triangles.size()});

  std::uint64_t finest_count = 0;
  for (std::uint32_t level = options.coarsest_level; level <= options.finest_level; ++level) {
    const auto points = sphere_points(level);
    std::vector<PointRecord> records;
    for (const auto& p : points) records.push_back(encode_point(p));
    // 16-bit normals at rest: the records read back exactly as encode_point made them.
    writer.add(pkg::SectionKind::lod_points, level, encode_lod_points(records, level, 16),
               {.codec = options.codec, .item_count = records.size()});

    const std::uint32_t ps = std::min(options.page_size, 1u << level);
    std::map<std::uint64_t, std::pair<std::array<std::uint32_t, 3>, std::vector<std::uint32_t>>> pages;
    for (std::uint32_t id = 0; id < points.size(); ++id) {
      const auto& c = points[id].cell;
      std::array<std::uint32_t, 3> page = {c.x / ps, c.y / ps, c.z / ps};
      auto& [coord, cells] = pages[morton_code(page[0], page[1], page[2])];
      coord = page;
      if (cells.empty()) cells.assign(std::size_t(ps) * ps * ps, kEmptyCell);
      cells[(std::size_t(c.z % ps) * ps + c.y % ps) * ps + c.x % ps] = id;
    }
    LookupPagesBuilder builder(level, {ps, ps, ps}, options.codec);
    for (auto& [key, page] : pages) {
      std::uint32_t first = kEmptyCell, count = 0;
      for (auto id : page.second)
        if (id != kEmptyCell) {
          first = std::min(first, id);
          ++count;
        }
      builder.add_page(page.first, page.second, first, count);
    }
    builder.write(writer);
    if (level == options.finest_level) finest_count = points.size();
  }
  writer.commit();
  return finest_count;
}

std::vector<std::byte> bytes_of(std::string_view text) {
  const auto bytes = std::as_bytes(std::span(text));
  return {bytes.begin(), bytes.end()};
}

std::vector<std::byte> read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<char> chars((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::byte> bytes(chars.size());
  std::memcpy(bytes.data(), chars.data(), chars.size());
  return bytes;
}

void write_file(const std::filesystem::path& path, const std::vector<std::byte>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

}  // namespace vxp::test
