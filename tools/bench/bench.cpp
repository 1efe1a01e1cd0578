#include "bench.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>

#include "tools/bench/bench_common.h"
#include "tools/common/progress.h"
#include "tools/render/frame_comparison.h"
#include "tools/render/reference_mesh.h"
#include "vxp/formats/error.h"
#include "vxp/runtime/mesh_object.h"
#include "vxp/runtime/voxel_object.h"

namespace vxp {

namespace {

struct View {
  std::string name;
  Camera camera;
};

double median_of(std::vector<double> values) { return spread(std::move(values))["median"].get<double>(); }

// PSNR of identical images is infinite; JSON has no infinity, so it is reported as 100 dB.
double finite_psnr(double psnr) { return std::isfinite(psnr) ? std::min(psnr, 100.0) : 100.0; }

nlohmann::json error_json(const FrameComparison& c) {
  return {{"silhouette_iou", c.silhouette_iou},         {"hole_percent", 100.0 * c.hole_fraction},
          {"depth_rms_voxels", c.depth_error_rms},      {"depth_mean_voxels", c.depth_error_mean},
          {"normal_mean_degrees", c.normal_error_mean}, {"normal_p95_degrees", c.normal_error_p95},
          {"psnr_db", finite_psnr(c.colour_psnr)},      {"non_finite_values", c.non_finite_values}};
}

// Stored bytes of each section kind at `level`.
nlohmann::json section_bytes(const PackageReader& reader, std::uint32_t level) {
  nlohmann::json bytes = nlohmann::json::object();
  for (const SectionInfo& s : reader.sections())
    if (s.level == level) bytes[s.label().substr(0, s.label().find('['))] = s.stored_size;
  return bytes;
}

std::string size_name(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

}  // namespace

BenchOptions BenchOptions::quick(const std::filesystem::path& package, const std::filesystem::path& reference) {
  BenchOptions o;
  o.package = package;
  o.reference = reference;
  o.sizes = {{160, 90}};
  o.orbit_views = 1;
  o.close_up = true;
  o.warmup = 1;
  o.repeats = 2;
  const VoxelObject object(package);
  const auto& levels = object.levels();
  o.levels = {levels.size() > 1 ? levels[levels.size() - 2] : levels.back(), levels.back()};
  if (o.levels[0] == o.levels[1]) o.levels.pop_back();
  return o;
}

nlohmann::json run_bench(const BenchOptions& options, Progress* progress) {
  if (options.repeats < 1 || options.warmup < 0 || options.orbit_views < 0 || options.sizes.empty())
    throw Error(ErrorKind::usage, "bench: repeats must be at least 1, warm-up and views not negative, a size given");
  VoxelObject object(options.package);
  const MeshObject mesh(load_reference_mesh(options.reference));
  std::vector<std::uint32_t> levels = options.levels;
  if (levels.empty()) {
    for (std::uint32_t l : object.levels())
      if (l >= 7) levels.push_back(l);
    if (levels.empty()) levels.push_back(object.levels().back());
  }
  for (std::uint32_t l : levels) object.stored_level(l, true);  // usage error naming the stored levels

  const Sphere bounds = object.source_bounds();
  std::vector<View> views;
  for (int i = 0; i < options.orbit_views; ++i) {
    const double yaw = 30 + 360.0 * i / options.orbit_views;
    views.push_back({"orbit " + std::to_string(static_cast<int>(yaw)), orbit_camera(bounds, yaw, 20)});
  }
  if (options.close_up) views.push_back({"close-up", orbit_camera(bounds, 30, 20, 1.15)});
  if (views.empty()) throw Error(ErrorKind::usage, "bench: no views (--views 0 without a close-up)");

  Scene voxel_scene, mesh_scene;
  voxel_scene.voxels.push_back(&object);
  mesh_scene.meshes.push_back(&mesh);
  const PackageReader& reader = object.reader();

  nlohmann::json runs = nlohmann::json::array();
  for (const auto& [width, height] : options.sizes) {
    RenderSettings settings;
    settings.width = width;
    settings.height = height;
    settings.lookup = options.lookup;
    settings.surface_slab_cells = options.surface_slab_cells;
    settings.stats = true;
    Renderer renderer(settings);
    for (const View& view : views) {
      renderer.settings().mode = RenderMode::mesh;
      renderer.render(mesh_scene, view.camera);
      const FrameImages reference = renderer.read_back();
      for (std::uint32_t level : levels) {
        for (RenderMode mode : options.modes) {
          renderer.settings().mode = mode;
          renderer.settings().lod = static_cast<int>(level);
          for (int i = 0; i < options.warmup; ++i) renderer.render(voxel_scene, view.camera);
          std::vector<FrameStats> frames;
          for (int i = 0; i < options.repeats; ++i) frames.push_back(renderer.render(voxel_scene, view.camera));
          const FrameImages frame = renderer.read_back();
          const FrameStats& last = frames.back();
          nlohmann::json passes = nlohmann::json::object();
          for (std::size_t p = 0; p < last.gpu_ms.size(); ++p) {
            std::vector<double> values;
            for (const FrameStats& f : frames) values.push_back(f.gpu_ms[p].second);
            passes[last.gpu_ms[p].first] = spread(values);
          }
          std::vector<double> gpu, cpu;
          for (const FrameStats& f : frames) {
            gpu.push_back(f.gpu_total_ms);
            cpu.push_back(f.cpu_ms);
          }
          const SectionInfo* points = reader.find(pkg::SectionKind::lod_points, level);
          runs.push_back({{"mode", to_string(mode)},
                          {"level", level},
                          {"size", size_name(width, height)},
                          {"view", view.name},
                          {"voxels", points ? points->item_count : 0},
                          {"gpu_ms", passes},
                          {"frame_gpu_ms", spread(gpu)},
                          {"cpu_ms", spread(cpu)},
                          {"counts",
                           {{"slots_filled", last.slots_filled},
                            {"mean_steps", last.mean_steps},
                            {"max_steps", last.max_steps},
                            {"billboards", last.billboards},
                            {"pages_resident", last.pages_resident}}},
                          {"gpu_bytes", last.gpu_bytes},
                          {"error", error_json(compare_frames(frame, reference, object.cell_size_world(level)))}});
          if (progress) progress->advance(1);
        }
      }
    }
  }

  // Per mode x level x size: medians over the views of the frame times, means of the errors.
  std::map<std::tuple<std::string, std::uint32_t, std::string>, std::vector<const nlohmann::json*>> groups;
  for (const auto& run : runs) groups[{run["mode"], run["level"], run["size"]}].push_back(&run);
  nlohmann::json summary = nlohmann::json::array();
  std::map<std::tuple<std::string, std::uint32_t, std::string>, double> frame_ms;
  for (const auto& [key, members] : groups) {
    std::vector<double> gpu, cpu;
    nlohmann::json error = nlohmann::json::object();
    for (const auto* run : members) {
      gpu.push_back((*run)["frame_gpu_ms"]["median"]);
      cpu.push_back((*run)["cpu_ms"]["median"]);
      for (const auto& [name, value] : (*run)["error"].items())
        error[name] = error.value(name, 0.0) + value.get<double>() / members.size();
    }
    frame_ms[key] = median_of(gpu);
    summary.push_back({{"mode", std::get<0>(key)},
                       {"level", std::get<1>(key)},
                       {"size", std::get<2>(key)},
                       {"voxels", (*members.front())["voxels"]},
                       {"frame_gpu_ms", median_of(gpu)},
                       {"cpu_ms", median_of(cpu)},
                       {"fps", 1000.0 / std::max(median_of(cpu), 1e-9)},
                       {"error", error}});
  }

  // The paper's claims as ratios of one run.
  nlohmann::json ratios = nlohmann::json::array();
  for (const auto& [w, h] : options.sizes) {
    const std::string size = size_name(w, h);
    for (std::uint32_t level : levels) {
      nlohmann::json r{{"size", size}, {"level", level}};
      const auto ssbvb = frame_ms.find({"ssbvb", level, size});
      if (ssbvb == frame_ms.end()) continue;
      for (const char* other : {"raytrace", "points"}) {
        const auto it = frame_ms.find({other, level, size});
        if (it != frame_ms.end()) r[std::string("ssbvb_over_") + other] = ssbvb->second / std::max(it->second, 1e-9);
      }
      const auto coarsest = frame_ms.find({"ssbvb", levels.front(), size});
      if (coarsest != frame_ms.end())
        r["ssbvb_over_ssbvb_at_level_" + std::to_string(levels.front())] =
            ssbvb->second / std::max(coarsest->second, 1e-9);
      ratios.push_back(r);
    }
  }

  nlohmann::json package_levels = nlohmann::json::array();
  for (std::uint32_t level : levels) {
    const SectionInfo* points = reader.find(pkg::SectionKind::lod_points, level);
    package_levels.push_back({{"level", level},
                              {"voxels", points ? points->item_count : 0},
                              {"stored_bytes", section_bytes(reader, level)}});
  }

  nlohmann::json sizes = nlohmann::json::array();
  for (const auto& [w, h] : options.sizes) sizes.push_back(size_name(w, h));
  std::vector<std::string> modes;
  for (RenderMode m : options.modes) modes.push_back(to_string(m));
  std::vector<std::string> view_names;
  for (const View& v : views) view_names.push_back(v.name);
  return {{"date", today()},
          {"machine", machine_json()},
          {"package", options.package.string()},
          {"reference", options.reference.string()},
          {"options",
           {{"modes", modes},
            {"levels", levels},
            {"sizes", sizes},
            {"views", view_names},
            {"warmup", options.warmup},
            {"repeats", options.repeats},
            {"lookup", to_string(options.lookup)}}},
          {"units",
           {{"times", "milliseconds"},
            {"depth", "voxels (cells of the drawn level)"},
            {"normal", "degrees"},
            {"psnr", "dB (100 for identical images)"},
            {"bytes", "bytes"}}},
          {"package_levels", package_levels},
          {"runs", runs},
          {"summary", summary},
          {"ratios", ratios}};
}

void write_bench_csv(const nlohmann::json& bench, const std::filesystem::path& folder) {
  std::error_code error;
  std::filesystem::create_directories(folder, error);
  auto open = [&](const char* name) {
    std::ofstream out(folder / name);
    if (!out) throw Error(ErrorKind::environment, (folder / name).string() + ": cannot write");
    return out;
  };
  const char* error_names[] = {"silhouette_iou",      "hole_percent",       "depth_rms_voxels", "depth_mean_voxels",
                               "normal_mean_degrees", "normal_p95_degrees", "psnr_db"};
  {
    std::ofstream out = open("runs.csv");
    out << "mode,level,size,view,voxels,frame_gpu_ms_median,frame_gpu_ms_min,frame_gpu_ms_max,cpu_ms_median,"
           "slots_filled,mean_steps,billboards";
    for (const char* e : error_names) out << ',' << e;
    out << '\n';
    for (const auto& r : bench["runs"]) {
      out << r["mode"].get<std::string>() << ',' << r["level"] << ',' << r["size"].get<std::string>() << ','
          << r["view"].get<std::string>() << ',' << r["voxels"] << ',' << r["frame_gpu_ms"]["median"] << ','
          << r["frame_gpu_ms"]["min"] << ',' << r["frame_gpu_ms"]["max"] << ',' << r["cpu_ms"]["median"] << ','
          << r["counts"]["slots_filled"] << ',' << r["counts"]["mean_steps"] << ',' << r["counts"]["billboards"];
      for (const char* e : error_names) out << ',' << r["error"][e];
      out << '\n';
    }
  }
  std::ofstream out = open("summary.csv");
  out << "mode,level,size,voxels,frame_gpu_ms,cpu_ms,fps";
  for (const char* e : error_names) out << ',' << e;
  out << '\n';
  for (const auto& s : bench["summary"]) {
    out << s["mode"].get<std::string>() << ',' << s["level"] << ',' << s["size"].get<std::string>() << ','
        << s["voxels"] << ',' << s["frame_gpu_ms"] << ',' << s["cpu_ms"] << ',' << s["fps"];
    for (const char* e : error_names) out << ',' << s["error"][e];
    out << '\n';
  }
  if (!out) throw Error(ErrorKind::environment, (folder / "summary.csv").string() + ": cannot write");
}

}  // namespace vxp
