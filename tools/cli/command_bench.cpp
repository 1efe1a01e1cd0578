// vxp bench: run time against error for a package and its source mesh (tools/bench/bench.h), as JSON, CSV,
// plots (scripts/plot-bench, matplotlib) and a text table.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>

#include "command.h"
#include "tools/bench/bench.h"
#include "tools/bench/scene_bench.h"
#include "tools/common/heap_settings.h"
#include "tools/common/progress.h"
#include "tools/render/scene_file.h"
#include "view_options.h"
#include "vxp/formats/error.h"
#include "vxp/formats/metadata.h"
#include "vxp/formats/package_reader.h"
#include "vxp/runtime/gl_context.h"

namespace vxp::cli {

namespace {

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> parts;
  std::size_t at = 0;
  while (at <= text.size()) {
    const std::size_t comma = std::min(text.find(',', at), text.size());
    if (comma > at) parts.push_back(text.substr(at, comma - at));
    at = comma + 1;
  }
  return parts;
}

int parse_int(const std::string& option, const std::string& text) {
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || v < 0 || v > 100000)
    throw Error(ErrorKind::usage, option + " '" + text + "': expected a whole number");
  return static_cast<int>(v);
}

// "7-11", "9", "7,9,11" or "all" (empty: the bench's default).
std::vector<std::uint32_t> parse_levels(const std::string& text) {
  std::vector<std::uint32_t> levels;
  if (text == "all" || text.empty()) return levels;
  for (const std::string& part : split(text)) {
    const auto dash = part.find('-');
    const int lo = parse_int("--levels", part.substr(0, dash));
    const int hi = dash == std::string::npos ? lo : parse_int("--levels", part.substr(dash + 1));
    if (lo > hi || hi > 16) throw Error(ErrorKind::usage, "--levels '" + text + "': expected levels 0..16, e.g. 7-11");
    for (int l = lo; l <= hi; ++l) levels.push_back(static_cast<std::uint32_t>(l));
  }
  return levels;
}

std::vector<std::pair<int, int>> parse_sizes(const std::string& text) {
  std::vector<std::pair<int, int>> sizes;
  for (const std::string& part : split(text)) sizes.push_back(parse_image_size("--sizes", part));
  if (sizes.empty()) throw Error(ErrorKind::usage, "--sizes: give at least one WxH");
  return sizes;
}

// The offline stages of the reference at the package's finest level, by running this very binary's
// `convert --json` into a temporary file: its own peak memory, the same code as a user's conversion.
nlohmann::json measure_stages(const std::string& reference, const std::string& package) {
  const Metadata metadata = read_metadata(PackageReader(package));
  const auto folder = std::filesystem::temp_directory_path() / ("vxp-bench-stages-" + std::to_string(::getpid()));
  std::filesystem::create_directories(folder);
  const auto out = folder / "stages.vxp", json = folder / "convert.json";
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  auto quote = [](const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
  };
  const std::string command = quote(self) + " convert " + quote(reference) + " -o " + quote(out.string()) +
                              " --level " + std::to_string(metadata.grid.finest_level) + " --json -q > " +
                              quote(json.string());
  const int status = std::system(command.c_str());
  nlohmann::json result;
  if (status == 0) {
    std::ifstream in(json);
    result = nlohmann::json::parse(in, nullptr, false);
  }
  std::filesystem::remove_all(folder);
  if (status != 0 || result.is_discarded())
    throw Error(ErrorKind::environment,
                "bench --stages: `vxp convert " + reference + "` failed (status " + std::to_string(status) + ")");
  result.erase("levels");
  return result;
}

void print_table(const nlohmann::json& bench) {
  std::printf("%s, %s (%s)\n", bench["machine"]["gl_renderer"].get<std::string>().c_str(),
              bench["machine"]["cpu"].get<std::string>().c_str(), bench["date"].get<std::string>().c_str());
  // Depth errors in cells of the level: the mean (what a surface's distance from the mesh is) and the RMS (which
  // the few pixels across a depth discontinuity dominate).
  std::printf("%-9s %5s %10s %11s %9s %8s %8s %9s %10s %9s %9s %8s\n", "mode", "level", "size", "voxels", "frame ms",
              "cpu ms", "IoU", "holes %", "depth mean", "depth rms", "normal °", "PSNR");
  for (const auto& s : bench["summary"]) {
    const auto& e = s["error"];
    std::printf("%-9s %5d %10s %11llu %9.2f %8.2f %8.4f %9.3f %10.3f %9.3f %9.2f %8.2f\n",
                s["mode"].get<std::string>().c_str(), s["level"].get<int>(), s["size"].get<std::string>().c_str(),
                s["voxels"].get<unsigned long long>(), s["frame_gpu_ms"].get<double>(), s["cpu_ms"].get<double>(),
                e["silhouette_iou"].get<double>(), e["hole_percent"].get<double>(),
                e["depth_mean_voxels"].get<double>(), e["depth_rms_voxels"].get<double>(),
                e["normal_mean_degrees"].get<double>(), e["psnr_db"].get<double>());
  }
  std::printf("ratios (frame GPU time, same run):\n");
  for (const auto& r : bench["ratios"]) {
    std::printf("  %s level %d:", r["size"].get<std::string>().c_str(), r["level"].get<int>());
    for (const auto& [name, value] : r.items())
      if (name != "size" && name != "level") std::printf(" %s %.3f", name.c_str(), value.get<double>());
    std::printf("\n");
  }
}

void print_scene_table(const nlohmann::json& bench) {
  std::printf("%s, %s (%s): %s, %llu instances, %s, %s\n", bench["machine"]["gl_renderer"].get<std::string>().c_str(),
              bench["machine"]["cpu"].get<std::string>().c_str(), bench["date"].get<std::string>().c_str(),
              bench["scene"].get<std::string>().c_str(), bench["instances"].get<unsigned long long>(),
              bench["size"].get<std::string>().c_str(),
              bench.value("batch_instances", true) ? "batched passes" : "passes per instance");
  std::printf("%-9s %-7s %9s %9s %9s %7s %8s %8s %7s %7s\n", "mode", "what", "cpu ms", "gpu ms", "pixels", "drawn",
              "occluded", "culled", "layers", "groups");
  for (const auto& [mode, m] : bench["modes"].items()) {
    for (const char* what : {"scene", "single"}) {
      if (!m.contains(what)) continue;
      const auto& r = m[what];
      std::printf("%-9s %-7s %9.2f %9.2f %9llu %7d %8d %8d %7d %7d\n", mode.c_str(), what,
                  r["cpu_ms"]["median"].get<double>(), r["gpu_ms"]["median"].get<double>(),
                  r["covered_pixels"].get<unsigned long long>(), r["instances_drawn"].get<int>(),
                  r["instances_occluded"].get<int>(), r["instances_culled"].get<int>(), r.value("batch_layers", 0),
                  r.value("batch_groups", 0));
    }
    if (m.contains("scene_over_single_cpu_ms"))
      std::printf("%-9s scene / single: cpu %.2f, gpu %.2f\n", mode.c_str(),
                  m["scene_over_single_cpu_ms"].get<double>(), m["scene_over_single_gpu_ms"].get<double>());
  }
  if (bench.contains("streaming")) {
    const auto& s = bench["streaming"];
    std::printf(
        "streaming under %.1f MiB: peak %.1f MiB resident, complete at frame %s of %d\n",
        s["budget_bytes"].get<double>() / 1048576.0, s["peak_resident_bytes"].get<double>() / 1048576.0,
        s["complete_at_frame"].is_null() ? "never" : std::to_string(s["complete_at_frame"].get<int>() + 1).c_str(),
        s["frames"].get<int>());
  }
}

// vxp bench SCENE.json (tools/bench/scene_bench.h).
nlohmann::json run_scene(const std::string& scene, const std::string& modes, const std::string& sizes, int warmup,
                         int repeats, bool single, double gpu_budget_mb, double upload_budget_mb, int path_frames,
                         const std::string& lookup, bool batch_instances, const GlobalOptions& global) {
  SceneBenchOptions options;
  options.batch_instances = batch_instances;
  options.scene = scene;
  options.modes.clear();
  for (const std::string& m : split(modes)) {
    const RenderMode mode = parse_mode("--modes", m);
    if (mode == RenderMode::mesh) throw Error(ErrorKind::usage, "--modes: a scene bench times ssbvb, points, raytrace");
    options.modes.push_back(mode);
  }
  const auto size = parse_sizes(sizes);
  if (size.size() != 1) throw Error(ErrorKind::usage, "--sizes: a scene bench takes one size");
  options.width = size.front().first;
  options.height = size.front().second;
  if (warmup < 0 || repeats < 1) throw Error(ErrorKind::usage, "--warmup must be 0 or more and --repeats 1 or more");
  options.warmup = warmup;
  options.repeats = repeats;
  options.single = single;
  if (!(gpu_budget_mb >= 0) || !(upload_budget_mb > 0) || path_frames < 0)
    throw Error(ErrorKind::usage,
                "--gpu-budget must be 0 or more, --upload-budget more than 0, --path-frames 0 or more");
  options.gpu_budget_bytes = static_cast<std::uint64_t>(gpu_budget_mb * 1048576.0);
  options.upload_bytes_per_frame = static_cast<std::uint64_t>(upload_budget_mb * 1048576.0);
  options.path_frames = path_frames;
  options.lookup = parse_lookup("--lookup", lookup);
  read_scene_file(scene);     // its errors before any GL work
  tune_heap_for_rendering();  // as vxp render does: timed frames stream the same way
  GlContext context;
  Progress progress("bench", options.modes.size() * (single ? 2 : 1), global.show_progress());
  return run_scene_bench(options, &progress);
}

}  // namespace

void add_bench_command(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    std::string package, reference, modes = "ssbvb,points,raytrace", levels, sizes = "1280x720", lookup = "auto";
    std::string csv, plot, output;
    int views = 4, warmup = 1, repeats = 5;
    bool no_close_up = false, quick = false, stages = false, no_single = false, per_instance = false;
    double gpu_budget = 0, upload_budget = 64;
    int path_frames = 0;
    float surface_slab = RenderSettings{}.surface_slab_cells;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("bench", "Measure run time against error (modes x levels x sizes x views)");
  sub->add_option("package", o->package, "The .vxp package, or a scene file (.json: its cost against one instance)")
      ->required();
  sub->add_option("--reference", o->reference, "The source mesh (the error reference; packages only, required)");
  sub->add_option("--modes", o->modes, "Comma-separated: ssbvb, points, raytrace")->capture_default_str();
  sub->add_option("--levels", o->levels, "Levels: 7-11, 9, 7,9,11 or all (default: 7 up to the finest)");
  sub->add_option("--sizes", o->sizes, "Resolutions WxH[,WxH...]")->capture_default_str();
  sub->add_option("--views", o->views, "Orbit views around the object")->capture_default_str();
  sub->add_flag("--no-close-up", o->no_close_up, "Leave out the close-up view (the object filling the screen)");
  sub->add_option("--warmup", o->warmup, "Untimed frames before each case")->capture_default_str();
  sub->add_option("--repeats", o->repeats, "Timed frames per case")->capture_default_str();
  sub->add_option("--lookup", o->lookup, "Lookup back end: auto, sparse or paged")->capture_default_str();
  sub->add_option("--surface-slab", o->surface_slab,
                  "Packages: a ray sees a voxel only within this many cells of its surface plane (0: whole cubes)")
      ->capture_default_str();
  sub->add_flag("--quick", o->quick, "A preset that runs in seconds on llvmpipe (160x90, 2 levels, 2 views)");
  sub->add_flag("--stages", o->stages, "Also convert the reference at the package's level and report each stage");
  sub->add_option("--csv", o->csv, "Write runs.csv and summary.csv into this folder");
  sub->add_option("--plot", o->plot, "Write PNG plots into this folder (scripts/plot-bench, python3-matplotlib)");
  sub->add_option("-o,--output", o->output, "Also write the JSON document to this file");
  sub->add_flag("--no-single", o->no_single, "Scenes: leave out the single instance at the scene's screen area");
  sub->add_option("--gpu-budget", o->gpu_budget, "Scenes: also stream along the camera path under this budget, MB");
  sub->add_option("--upload-budget", o->upload_budget, "Scenes: MB uploaded per frame while streaming")
      ->capture_default_str();
  sub->add_option("--path-frames", o->path_frames, "Scenes: frames of the streaming run (0: the camera path's)");
  sub->add_flag("--per-instance", o->per_instance,
                "Scenes: run each instance's passes on their own (no batching; the reference to compare with)");
  sub->callback([o, sub, &global] {
    if (is_scene_file(o->package)) {
      const std::string modes = sub->count("--modes") ? o->modes : "ssbvb,points";
      const nlohmann::json bench =
          run_scene(o->package, modes, o->sizes, o->warmup, o->repeats, !o->no_single, o->gpu_budget, o->upload_budget,
                    o->path_frames, o->lookup, !o->per_instance, global);
      if (!o->output.empty()) {
        std::ofstream out(o->output);
        out << bench.dump(2) << "\n";
        if (!out) throw Error(ErrorKind::environment, o->output + ": cannot write");
      }
      if (global.json)
        std::cout << bench.dump(2) << "\n";
      else
        print_scene_table(bench);
      return;
    }
    if (o->reference.empty()) throw Error(ErrorKind::usage, "bench " + o->package + ": --reference MESH is required");
    BenchOptions options;
    if (o->quick) {
      options = BenchOptions::quick(o->package, o->reference);
    } else {
      options.package = o->package;
      options.reference = o->reference;
      options.levels = parse_levels(o->levels);
      options.sizes = parse_sizes(o->sizes);
      options.orbit_views = o->views;
      options.close_up = !o->no_close_up;
      options.warmup = o->warmup;
      options.repeats = o->repeats;
    }
    options.modes.clear();
    for (const std::string& m : split(o->modes)) {
      const RenderMode mode = parse_mode("--modes", m);
      if (mode == RenderMode::mesh) throw Error(ErrorKind::usage, "--modes: mesh is the reference, always rendered");
      options.modes.push_back(mode);
    }
    options.lookup = parse_lookup("--lookup", o->lookup);
    if (!(o->surface_slab >= 0) || !std::isfinite(o->surface_slab))
      throw Error(ErrorKind::usage, "--surface-slab must be 0 (whole cubes) or more cells");
    options.surface_slab_cells = o->surface_slab;
    // Debian's python3 (where python3-matplotlib installs), not whichever python3 a PATH puts first.
    const std::string python = std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
    if (!o->plot.empty() && std::system((python + " -c 'import matplotlib' 2>/dev/null").c_str()) != 0)
      throw Error(ErrorKind::environment, "--plot needs python3 with matplotlib (apt-get install python3-matplotlib)");

    tune_heap_for_rendering();  // as vxp render does
    GlContext context;
    const std::size_t cases = options.sizes.size() * (options.orbit_views + options.close_up) *
                              std::max<std::size_t>(options.levels.size(), 1) * options.modes.size();
    nlohmann::json bench;
    {
      Progress progress("bench", cases, global.show_progress());
      bench = run_bench(options, &progress);
    }
    if (o->stages) bench["stages"] = measure_stages(o->reference, o->package);
    if (!o->output.empty()) {
      std::ofstream out(o->output);
      out << bench.dump(2) << "\n";
      if (!out) throw Error(ErrorKind::environment, o->output + ": cannot write");
    }
    if (!o->csv.empty()) write_bench_csv(bench, o->csv);
    if (!o->plot.empty()) {
      const auto json = std::filesystem::temp_directory_path() / ("vxp-bench-" + std::to_string(::getpid()) + ".json");
      std::ofstream(json) << bench.dump();
      const std::string command =
          python + " '" VXP_SOURCE_DIR "/scripts/plot-bench' '" + json.string() + "' '" + o->plot + "'";
      const int status = std::system(command.c_str());
      std::filesystem::remove(json);
      if (status != 0)
        throw Error(ErrorKind::environment,
                    "--plot: scripts/plot-bench failed (status " + std::to_string(status) + ")");
    }
    if (global.json)
      std::cout << bench.dump(2) << "\n";
    else
      print_table(bench);
  });
}

}  // namespace vxp::cli
