// The reference a conversion is measured against: OpenVDB's meshToVolume (openvdb::tools::
// meshToUnsignedDistanceField, a one-voxel band, what a user would otherwise call to voxelize a mesh) on the
// same triangles and the same grid as `vxp convert --level L`, and vxp's own voxelize stage (every tile's voxels
// with their attributes, as convert streams them) beside it. One method per run, so that each run's peak memory
// is its own; tests/benchmarks/compare-convert runs them and `vxp convert` alternately.
//
//   mesh_to_volume MESH --level L [--method openvdb|vxp-voxelize|vxp-voxelize-vdb] [--repeat N]
//
// Prints one JSON object: method, level, triangles, voxels (OpenVDB: active band voxels; vxp: set voxels),
// seconds and cpu_seconds (medians over the repeats; cpu is user + system of the whole process, every thread),
// peak_rss_bytes. Import is not timed (both start from the same triangles in memory).
#include <openvdb/tools/MeshToVolume.h>
#include <sys/resource.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tools/voxelize/surface_voxelizer.h"
#include "tools/voxelize/voxelize.h"

namespace {

double cpu_seconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         1e-6 * double(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

std::uint64_t run_openvdb(const vxp::TriangleSoup& soup, const vxp::GridTransform& grid,
                          const std::vector<openvdb::Vec3s>& points, const std::vector<openvdb::Vec3I>& triangles) {
  auto transform = openvdb::math::Transform::createLinearTransform(grid.voxel_size);
  transform->postTranslate(openvdb::Vec3d(grid.origin[0], grid.origin[1], grid.origin[2]) + 0.5 * grid.voxel_size);
  (void)soup;
  auto sdf = openvdb::tools::meshToUnsignedDistanceField<openvdb::FloatGrid>(*transform, points, triangles, {}, 1.0f);
  return sdf->activeVoxelCount();
}

std::uint64_t run_vxp_stream(const vxp::TriangleSoup& soup, std::uint32_t level, const std::string& path) {
  vxp::VoxelizeOptions options;
  options.level = level;
  const vxp::SurfaceVoxelizer voxelizer(soup, options, path);
  tbb::enumerable_thread_specific<std::vector<vxp::SurfaceVoxel>> out;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, voxelizer.tile_count(), 1),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      auto& voxels = out.local();
                      for (std::size_t i = range.begin(); i != range.end(); ++i) {
                        voxels.clear();
                        voxelizer.voxelize_tile(i, voxels);
                      }
                    });
  return voxelizer.stats().voxels;
}

std::uint64_t run_vxp_grids(const vxp::TriangleSoup& soup, std::uint32_t level, const std::string& path) {
  vxp::VoxelizeOptions options;
  options.level = level;
  return vxp::voxelize(soup, options, path).surface->activeVoxelCount();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  std::string mesh, method = "openvdb";
  std::uint32_t level = 0;
  int repeat = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--level" && i + 1 < argc) {
      level = static_cast<std::uint32_t>(std::atoi(argv[++i]));
    } else if (a == "--method" && i + 1 < argc) {
      method = argv[++i];
    } else if (a == "--repeat" && i + 1 < argc) {
      repeat = std::max(1, std::atoi(argv[++i]));
    } else if (mesh.empty() && a[0] != '-') {
      mesh = a;
    } else {
      std::fprintf(stderr,
                   "usage: mesh_to_volume MESH --level L [--method openvdb|vxp-voxelize|vxp-voxelize-vdb] "
                   "[--repeat N]\n");
      return 1;
    }
  }
  if (mesh.empty() || level < 1 || level > 16 ||
      (method != "openvdb" && method != "vxp-voxelize" && method != "vxp-voxelize-vdb")) {
    std::fprintf(stderr, "mesh_to_volume: give a mesh, --level 1..16 and a known --method\n");
    return 1;
  }
  try {
    openvdb::initialize();
    const vxp::TriangleSoup soup = vxp::import_mesh(mesh);
    const vxp::GridTransform grid = vxp::padded_bounding_grid(soup, level, mesh);
    std::vector<openvdb::Vec3s> points;
    std::vector<openvdb::Vec3I> triangles;
    if (method == "openvdb") {
      points.reserve(soup.corners.size());
      for (const auto& c : soup.corners)
        points.emplace_back(static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2]));
      for (std::size_t t = 0; t < soup.triangle_count(); ++t)
        triangles.emplace_back(static_cast<openvdb::Index32>(3 * t), static_cast<openvdb::Index32>(3 * t + 1),
                               static_cast<openvdb::Index32>(3 * t + 2));
    }
    std::vector<double> seconds, cpu;
    std::uint64_t voxels = 0;
    for (int r = 0; r < repeat; ++r) {
      const double cpu_start = cpu_seconds();
      const auto start = std::chrono::steady_clock::now();
      if (method == "openvdb")
        voxels = run_openvdb(soup, grid, points, triangles);
      else if (method == "vxp-voxelize")
        voxels = run_vxp_stream(soup, level, mesh);
      else
        voxels = run_vxp_grids(soup, level, mesh);
      seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      cpu.push_back(cpu_seconds() - cpu_start);
    }
    const nlohmann::json result = {{"method", method},
                                   {"mesh", mesh},
                                   {"level", level},
                                   {"triangles", soup.triangle_count()},
                                   {"voxels", voxels},
                                   {"repeats", repeat},
                                   {"seconds", median(seconds)},
                                   {"cpu_seconds", median(cpu)},
                                   {"peak_rss_bytes", vxp::peak_rss_bytes()}};
    std::printf("%s\n", result.dump().c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mesh_to_volume: %s\n", e.what());
    return 2;
  }
  return 0;
}
