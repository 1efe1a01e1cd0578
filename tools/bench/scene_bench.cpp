#include "tools/bench/scene_bench.h"

#include <algorithm>
#include <cmath>

#include "tools/bench/bench_common.h"
#include "tools/common/progress.h"
#include "tools/render/scene_loader.h"

namespace vxp {

namespace {

std::size_t covered(const FrameImages& f) {
  return static_cast<std::size_t>(std::count_if(f.coverage.begin(), f.coverage.end(), [](auto c) { return c != 0; }));
}

// Warm-up frames, then `repeats` timed ones of the same frame: medians of the wall and GPU times, the counters
// of the last frame and its coverage.
nlohmann::json time_frames(Renderer& renderer, const Scene& scene, const Camera& camera, const SceneBenchOptions& o) {
  for (int i = 0; i < o.warmup; ++i) renderer.render(scene, camera);
  std::vector<double> cpu, gpu;
  FrameStats last;
  for (int i = 0; i < o.repeats; ++i) {
    last = renderer.render(scene, camera);
    cpu.push_back(last.cpu_ms);
    gpu.push_back(last.gpu_total_ms);
  }
  const FrameImages images = renderer.read_back();
  std::uint64_t voxel_bytes = 0;
  for (const auto& [name, bytes] : last.gpu_bytes)
    if (name == "points" || name == "lookup") voxel_bytes += bytes;
  nlohmann::json result = frame_stats_json(last);
  result["cpu_ms"] = spread(cpu);
  result["gpu_ms"] = spread(gpu);
  result["covered_pixels"] = covered(images);
  result["points_and_lookup_gpu_bytes"] = voxel_bytes;
  return result;
}

RenderSettings settings_for(const SceneBenchOptions& o, RenderMode mode, const SceneDescription& scene) {
  RenderSettings s;
  s.width = o.width;
  s.height = o.height;
  s.mode = mode;
  s.lookup = o.lookup;
  s.stats = true;
  s.ambient = scene.ambient;
  s.batch_instances = o.batch_instances;
  return s;
}

// A camera on which one instance of `object` covers about `target` pixels: from the fitting orbit, moved
// along its axis by the square root of the coverage ratio (twice, the second step correcting the first).
Camera camera_covering(VoxelObject& object, std::size_t target, const SceneBenchOptions& o, const SceneDescription& d) {
  Scene single;
  single.voxels.push_back(&object);
  const Sphere bounds = object.source_bounds();
  double distance = 0;  // bounding radii; 0 fits the view
  Camera camera = orbit_camera(bounds, 30, 20, distance);
  distance = glm::length(camera.eye - bounds.centre) / bounds.radius;
  Renderer renderer(settings_for(o, RenderMode::ssbvb, d));
  for (int step = 0; step < 2; ++step) {
    renderer.render(single, camera);
    const std::size_t have = covered(renderer.read_back());
    if (have == 0 || target == 0) break;
    distance = std::clamp(distance * std::sqrt(double(have) / target), 1.05, 1000.0);
    camera = orbit_camera(bounds, 30, 20, distance);
  }
  return camera;
}

}  // namespace

nlohmann::json run_scene_bench(const SceneBenchOptions& o, Progress* progress) {
  LoadedScene loaded(read_scene_file(o.scene));
  const SceneDescription& d = loaded.description();
  const Camera camera = d.camera_at(0).value_or(orbit_camera(loaded.bounds(), 30, 20));
  const Scene scene = loaded.at_frame(0);
  const std::vector<DirectionalLight> lights = loaded.view_lights(camera);

  nlohmann::json result{{"date", today()},
                        {"machine", machine_json()},
                        {"scene", o.scene.string()},
                        {"instances", d.instances.size()},
                        {"size", std::to_string(o.width) + "x" + std::to_string(o.height)},
                        {"warmup", o.warmup},
                        {"repeats", o.repeats},
                        {"batch_instances", o.batch_instances}};
  std::uint64_t voxels = 0;
  for (const SceneInstance& i : d.instances) {
    const VoxelObject& object = *loaded.packages()[i.package];
    const SectionInfo* finest = object.reader().find(pkg::SectionKind::lod_points, object.levels().back());
    voxels += finest ? finest->item_count : 0;
  }
  result["finest_level_voxels_in_scene"] = voxels;

  nlohmann::json modes = nlohmann::json::object();
  std::size_t scene_coverage = 0;
  for (RenderMode mode : o.modes) {
    RenderSettings settings = settings_for(o, mode, d);
    if (!lights.empty()) settings.lights = lights;
    Renderer renderer(settings);
    modes[to_string(mode)]["scene"] = time_frames(renderer, scene, camera, o);
    if (mode == RenderMode::ssbvb || scene_coverage == 0)
      scene_coverage = modes[to_string(mode)]["scene"]["covered_pixels"].get<std::size_t>();
    if (progress) progress->advance();
  }
  if (o.single && !d.instances.empty()) {
    VoxelObject one(d.packages[d.instances.front().package].path);
    const Camera single_camera = camera_covering(one, scene_coverage, o, d);
    Scene single;
    single.voxels.push_back(&one);
    for (RenderMode mode : o.modes) {
      Renderer renderer(settings_for(o, mode, d));
      nlohmann::json& m = modes[to_string(mode)];
      m["single"] = time_frames(renderer, single, single_camera, o);
      for (const char* clock : {"cpu_ms", "gpu_ms"})
        m[std::string("scene_over_single_") + clock] =
            m["scene"][clock]["median"].get<double>() / std::max(m["single"][clock]["median"].get<double>(), 1e-9);
      if (progress) progress->advance();
    }
  }
  result["modes"] = modes;

  if (o.gpu_budget_bytes > 0) {
    RenderSettings settings = settings_for(o, RenderMode::ssbvb, d);
    settings.gpu_budget_bytes = o.gpu_budget_bytes;
    settings.upload_bytes_per_frame = o.upload_bytes_per_frame;
    LoadedScene streamed(read_scene_file(o.scene));  // its own GPU data, starting empty
    Renderer renderer(settings);
    const int frames = o.path_frames > 0 ? o.path_frames : d.path_frames > 0 ? d.path_frames : 60;
    nlohmann::json per_frame = nlohmann::json::array();
    int complete_at = -1;
    std::uint64_t peak = 0;
    for (int f = 0; f < frames; ++f) {
      const Camera c = streamed.description().camera_at(f).value_or(camera);
      if (!lights.empty()) renderer.settings().lights = streamed.view_lights(c);
      const FrameStats stats = renderer.render(streamed.at_frame(f), c);
      const StreamingStats& s = stats.stream;
      peak = std::max(peak, s.resident_bytes);
      if (complete_at < 0 && s.instances_standing_in == 0 && s.pending_in_view == 0) complete_at = f;
      nlohmann::json frame = streaming_json(s);
      frame["frame"] = f;
      frame["cpu_ms"] = stats.cpu_ms;
      per_frame.push_back(frame);
    }
    result["streaming"] = {
        {"budget_bytes", o.gpu_budget_bytes},
        {"upload_bytes_per_frame", o.upload_bytes_per_frame},
        {"frames", frames},
        {"peak_resident_bytes", peak},
        {"complete_at_frame", complete_at >= 0 ? nlohmann::json(complete_at) : nlohmann::json(nullptr)},
        {"per_frame", per_frame}};
  }
  return result;
}

}  // namespace vxp
