// vxp bench SCENE.json: the cost of a scene of many instances against the cost of one instance of its first
// package filling about the same screen area (the paper's Figure 9 claim: the SSBVB's cost is bound by the
// screen, not by the voxels behind it), per mode, and the streaming counters along the scene's camera path
// under a GPU memory budget. Ratios come from one run.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include <nlohmann/json.hpp>

#include "vxp/runtime/renderer.h"

namespace vxp {

class Progress;

struct SceneBenchOptions {
  std::filesystem::path scene;
  std::vector<RenderMode> modes{RenderMode::ssbvb, RenderMode::points};
  int width = 1280, height = 720;
  int warmup = 1;      // untimed frames per case
  int repeats = 5;     // timed frames per case
  bool single = true;  // also time one instance at the scene's screen coverage
  LookupBackend lookup = LookupBackend::automatic;
  std::uint64_t gpu_budget_bytes = 0;  // > 0: also stream along the camera path under this budget
  std::uint64_t upload_bytes_per_frame = 64ull << 20;
  int path_frames = 0;          // frames of the streaming run (0: the scene's camera path, or 60)
  bool batch_instances = true;  // RenderSettings::batch_instances (false: the passes per instance)
};

// Needs a current GL context. Throws what the scene loader and the renderer throw.
nlohmann::json run_scene_bench(const SceneBenchOptions& options, Progress* progress = nullptr);

}  // namespace vxp
