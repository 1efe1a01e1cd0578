// vxp bench: run time against error. For a package and its source mesh, every mode x level x resolution x view
// is rendered after warm-up frames, timed over repeated frames (GPU time per pass from timer queries, CPU time
// per frame: median, minimum, maximum) and compared with the source triangles rendered from the same camera
// (silhouette IoU, holes, depth error in voxels, normal error, PSNR). The result is one JSON document that the
// CSV writer and the plot script read; ratios between modes are taken from the same run.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "vxp/runtime/gpu_lookup_table.h"
#include "vxp/runtime/renderer.h"

namespace vxp {

class Progress;

struct BenchOptions {
  std::filesystem::path package;
  std::filesystem::path reference;  // the source mesh
  std::vector<RenderMode> modes{RenderMode::ssbvb, RenderMode::points, RenderMode::raytrace};
  std::vector<std::uint32_t> levels;  // empty: every stored level from 7 (or the coarsest above it) to the finest
  std::vector<std::pair<int, int>> sizes{{1280, 720}};
  int orbit_views = 4;   // yaw evenly around the object at 20 degrees pitch
  bool close_up = true;  // and one view from 1.15 bounding radii, where the object fills the screen
  int warmup = 1;        // frames rendered and not timed (shader compilation, uploads)
  int repeats = 5;       // timed frames per case
  LookupBackend lookup = LookupBackend::automatic;
  float surface_slab_cells = RenderSettings{}.surface_slab_cells;  // RenderSettings::surface_slab_cells

  // A preset small enough for a test on llvmpipe: 160x90, two levels, two views, two repeats.
  static BenchOptions quick(const std::filesystem::path& package, const std::filesystem::path& reference);
};

// Renders and measures every case; `progress` (may be null) advances once per case. Needs a current GL
// context. Throws vxp::Error (usage for a level the package does not store, bad_input for the files).
nlohmann::json run_bench(const BenchOptions& options, Progress* progress = nullptr);

// Writes runs.csv (one row per mode x level x size x view) and summary.csv (per mode x level x size) into
// `folder` (created if missing). Throws vxp::Error (environment) when it cannot write.
void write_bench_csv(const nlohmann::json& bench, const std::filesystem::path& folder);

}  // namespace vxp
