// vxp voxelize against openvdb::tools::meshToUnsignedDistanceField (what a user would otherwise call) on the same
// triangles, the same voxel size and a one-voxel narrow band. Report only: timings here are noisy (DESIGN.md).
//
//   build-vox/tests/benchmarks/voxelize_benchmark [--benchmark_filter=bunny]
// Models: the Stanford Bunny from ../shared/models, and the Stanford Dragon from $VXP_DRAGON (a .ply path; see
// scripts/fetch-model). Counters: triangles/s, voxels/s, voxels (vxp: set voxels; OpenVDB: active band voxels).
#include <benchmark/benchmark.h>

#include <openvdb/tools/MeshToVolume.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <cstdlib>
#include <filesystem>
#include <map>

#include "tools/common/progress.h"
#include "tools/voxelize/surface_voxelizer.h"
#include "tools/voxelize/voxelize.h"

namespace {

const vxp::TriangleSoup& soup_of(const std::string& path) {
  static std::map<std::string, vxp::TriangleSoup> cache;
  auto found = cache.find(path);
  if (found == cache.end()) found = cache.emplace(path, vxp::import_mesh(path)).first;
  return found->second;
}

void run_vxp(benchmark::State& state, const std::string& path, std::uint32_t level) {
  const vxp::TriangleSoup& soup = soup_of(path);
  vxp::VoxelizeOptions options;
  options.level = level;
  std::uint64_t voxels = 0;
  for (auto _ : state) {
    vxp::VoxelGridSet grids = vxp::voxelize(soup, options, path);
    voxels = grids.surface->activeVoxelCount();
    benchmark::DoNotOptimize(grids);
  }
  state.counters["voxels"] = static_cast<double>(voxels);
  state.counters["triangles/s"] =
      benchmark::Counter(static_cast<double>(soup.triangle_count()), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["voxels/s"] =
      benchmark::Counter(static_cast<double>(voxels), benchmark::Counter::kIsIterationInvariantRate);
}

// The voxelize stage of `vxp convert`: every tile's voxels with their attributes, in Morton order, no grids.
void run_vxp_stream(benchmark::State& state, const std::string& path, std::uint32_t level) {
  const vxp::TriangleSoup& soup = soup_of(path);
  vxp::VoxelizeOptions options;
  options.level = level;
  std::uint64_t voxels = 0;
  for (auto _ : state) {
    const vxp::SurfaceVoxelizer voxelizer(soup, options, path);
    tbb::enumerable_thread_specific<std::vector<vxp::SurfaceVoxel>> out;
    tbb::parallel_for(std::size_t(0), voxelizer.tile_count(), [&](std::size_t i) {
      auto& v = out.local();
      v.clear();
      voxelizer.voxelize_tile(i, v);
    });
    voxels = voxelizer.stats().voxels;
  }
  state.counters["voxels"] = static_cast<double>(voxels);
  state.counters["triangles/s"] =
      benchmark::Counter(static_cast<double>(soup.triangle_count()), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["voxels/s"] =
      benchmark::Counter(static_cast<double>(voxels), benchmark::Counter::kIsIterationInvariantRate);
}

void run_openvdb(benchmark::State& state, const std::string& path, std::uint32_t level) {
  const vxp::TriangleSoup& soup = soup_of(path);
  const vxp::GridTransform grid = vxp::padded_bounding_grid(soup, level, path);
  auto transform = openvdb::math::Transform::createLinearTransform(grid.voxel_size);
  transform->postTranslate(openvdb::Vec3d(grid.origin[0], grid.origin[1], grid.origin[2]) + 0.5 * grid.voxel_size);
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> triangles;
  points.reserve(soup.corners.size());
  for (std::size_t c = 0; c < soup.corners.size(); ++c)
    points.emplace_back(static_cast<float>(soup.corners[c][0]), static_cast<float>(soup.corners[c][1]),
                        static_cast<float>(soup.corners[c][2]));
  for (std::size_t t = 0; t < soup.triangle_count(); ++t)
    triangles.emplace_back(static_cast<openvdb::Index32>(3 * t), static_cast<openvdb::Index32>(3 * t + 1),
                           static_cast<openvdb::Index32>(3 * t + 2));
  std::uint64_t voxels = 0;
  for (auto _ : state) {
    auto sdf = openvdb::tools::meshToUnsignedDistanceField<openvdb::FloatGrid>(*transform, points, triangles, {}, 1.0f);
    voxels = sdf->activeVoxelCount();
    benchmark::DoNotOptimize(sdf);
  }
  state.counters["voxels"] = static_cast<double>(voxels);
  state.counters["triangles/s"] =
      benchmark::Counter(static_cast<double>(soup.triangle_count()), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["voxels/s"] =
      benchmark::Counter(static_cast<double>(voxels), benchmark::Counter::kIsIterationInvariantRate);
}

void register_model(const std::string& name, const std::string& path, std::initializer_list<std::uint32_t> levels) {
  if (path.empty() || !std::filesystem::exists(path)) return;
  for (const std::uint32_t level : levels) {
    const std::string suffix = name + "/level" + std::to_string(level);
    benchmark::RegisterBenchmark(("vxp_voxelize/" + suffix).c_str(), run_vxp, path, level)
        ->Unit(benchmark::kSecond)
        ->Iterations(1)
        ->UseRealTime();
    benchmark::RegisterBenchmark(("vxp_voxelize_stream/" + suffix).c_str(), run_vxp_stream, path, level)
        ->Unit(benchmark::kSecond)
        ->Iterations(1)
        ->UseRealTime();
    benchmark::RegisterBenchmark(("openvdb_meshToUDF/" + suffix).c_str(), run_openvdb, path, level)
        ->Unit(benchmark::kSecond)
        ->Iterations(1)
        ->UseRealTime();
  }
}

}  // namespace

int main(int argc, char** argv) {
  openvdb::initialize();
  register_model("bunny", VXP_SHARED_MODELS "/stanford-bunny/bunny.obj", {9, 10, 11, 12});
  const char* dragon = std::getenv("VXP_DRAGON");
  register_model("dragon", dragon ? dragon : "", {10, 11});
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
