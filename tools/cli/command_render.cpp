// vxp render: render a package or a scene file (docs/SCENES.md) headless (EGL) with the SSBVB renderer or
// one of its baselines, and write the image (PNG/EXR), optionally the G-buffer (--aux), per-pass statistics
// (--stats) and the error against the source mesh (--reference with --compare, packages only).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <tuple>

#include <unistd.h>

#include <glm/gtc/matrix_transform.hpp>

#include "command.h"
#include "tools/bench/bench_common.h"
#include "tools/common/heap_settings.h"
#include "tools/render/frame_comparison.h"
#include "tools/render/frame_output.h"
#include "tools/render/reference_mesh.h"
#include "tools/render/scene_loader.h"
#include "view_options.h"
#include "vxp/formats/error.h"
#include "vxp/runtime/gl_context.h"
#include "vxp/runtime/mesh_object.h"
#include "vxp/runtime/renderer.h"
#include "vxp/runtime/voxel_object.h"

namespace vxp::cli {

namespace {

struct RenderOptions {
  std::string package;  // or a scene file (.json)
  bool camera_given = false;
  bool frames_given = false;
  float skip_below = 0.0f;
  std::string occlusion = "on";
  std::string proxy = "level";
  float surface_slab = RenderSettings{}.surface_slab_cells;
  double gpu_budget_mb = 0;
  double upload_budget_mb = 64;
  std::string output = "render.png";
  bool no_image = false;  // statistics only: nothing written, and the image module (OpenImageIO) never loaded
  std::string aux;
  std::string size = "1280x720";
  double fov = 40;
  std::string camera = "orbit:30,20";
  std::string eye, target, up = "0,1,0";
  int frames = 1;
  std::string mode = "ssbvb";
  std::string lod = "auto";
  std::string lookup = "auto";
  std::string reference;
  bool compare = false;
  std::string billboards = "filled";
  std::string billboards_via = "auto";
  std::string smooth = "on";
  float smooth_max = 2.0f;
  float smooth_min_distance = 0.0f;
  std::string shading = "blinn-phong";
  std::string background = "0,0,0";
  std::string offset = "0,0,0";
  bool stats = false;
  std::string pass_timing = "queries";
  bool json_lines = false;
  int repeat = 1;
};

// The process's resident memory (Linux /proc), for long runs (--json-lines): 0 where it cannot be read.
std::uint64_t resident_bytes() {
  std::FILE* statm = std::fopen("/proc/self/statm", "r");
  if (!statm) return 0;
  unsigned long long pages = 0, resident = 0;
  const bool ok = std::fscanf(statm, "%llu %llu", &pages, &resident) == 2;
  std::fclose(statm);
  return ok ? resident * static_cast<std::uint64_t>(sysconf(_SC_PAGESIZE)) : 0;
}

std::vector<double> parse_numbers(const std::string& option, const std::string& text, std::size_t count) {
  std::vector<double> values;
  std::size_t at = 0;
  while (at <= text.size()) {
    const std::size_t comma = std::min(text.find(',', at), text.size());
    const std::string field = text.substr(at, comma - at);
    char* end = nullptr;
    const double v = std::strtod(field.c_str(), &end);
    if (field.empty() || *end != '\0' || !std::isfinite(v))
      throw Error(ErrorKind::usage, option + " '" + text + "': '" + field + "' is not a finite number");
    values.push_back(v);
    at = comma + 1;
  }
  if (values.size() != count)
    throw Error(ErrorKind::usage,
                option + " '" + text + "': expected " + std::to_string(count) + " numbers separated by commas");
  return values;
}

glm::dvec3 parse_vector(const std::string& option, const std::string& text) {
  const auto v = parse_numbers(option, text, 3);
  return {v[0], v[1], v[2]};
}

RenderSettings settings_from(const RenderOptions& o) {
  RenderSettings s;
  std::tie(s.width, s.height) = parse_image_size("--size", o.size);
  s.mode = parse_mode("--mode", o.mode);
  char* end = nullptr;
  if (o.lod != "auto") {
    const long level = std::strtol(o.lod.c_str(), &end, 10);
    if (o.lod.empty() || *end != '\0' || level < 0 || level > 16)
      throw Error(ErrorKind::usage, "--lod '" + o.lod + "': expected auto or a level 0..16");
    s.lod = static_cast<int>(level);
  }
  s.lookup = parse_lookup("--lookup", o.lookup);
  if (o.billboards != "filled" && o.billboards != "all")
    throw Error(ErrorKind::usage, "--billboards '" + o.billboards + "': expected filled or all");
  s.draw_filled_slots_only = o.billboards == "filled";
  s.billboards_via = parse_billboards_via_option("--billboards-via", o.billboards_via);
  if (o.smooth != "on" && o.smooth != "off")
    throw Error(ErrorKind::usage, "--smooth '" + o.smooth + "': expected on or off");
  s.smoothing = o.smooth == "on";
  s.smooth_max = o.smooth_max;
  s.smooth_min_distance = o.smooth_min_distance;
  if (o.shading != "lambert" && o.shading != "blinn-phong")
    throw Error(ErrorKind::usage, "--shading '" + o.shading + "': expected lambert or blinn-phong");
  s.blinn_phong = o.shading == "blinn-phong";
  const glm::dvec3 bg = parse_vector("--background", o.background);
  if (glm::any(glm::lessThan(bg, glm::dvec3(0))) || glm::any(glm::greaterThan(bg, glm::dvec3(1))))
    throw Error(ErrorKind::usage, "--background '" + o.background + "': expected R,G,B in [0,1] (sRGB)");
  s.background = glm::vec3(bg);
  s.stats = o.stats;
  if (o.pass_timing != "queries" && o.pass_timing != "finish")
    throw Error(ErrorKind::usage, "--pass-timing '" + o.pass_timing + "': expected queries or finish");
  s.finish_timed_passes = o.pass_timing == "finish";
  if (!(o.skip_below >= 0)) throw Error(ErrorKind::usage, "--skip-below must be 0 or more pixels");
  s.skip_below_pixels = o.skip_below;
  if (o.occlusion != "on" && o.occlusion != "off")
    throw Error(ErrorKind::usage, "--occlusion '" + o.occlusion + "': expected on or off");
  s.occlusion_culling = o.occlusion == "on";
  if (o.proxy != "level" && o.proxy != "object")
    throw Error(ErrorKind::usage, "--proxy '" + o.proxy + "': expected level or object");
  s.per_level_proxy = o.proxy == "level";
  if (!(o.surface_slab >= 0) || !std::isfinite(o.surface_slab))
    throw Error(ErrorKind::usage, "--surface-slab must be 0 (whole cubes) or more cells");
  s.surface_slab_cells = o.surface_slab;
  if (!(o.gpu_budget_mb >= 0) || !(o.upload_budget_mb > 0))
    throw Error(ErrorKind::usage, "--gpu-budget must be 0 (no streaming) or more, --upload-budget more than 0 (MB)");
  s.gpu_budget_bytes = static_cast<std::uint64_t>(o.gpu_budget_mb * 1048576.0);
  s.upload_bytes_per_frame = static_cast<std::uint64_t>(o.upload_budget_mb * 1048576.0);
  return s;
}

void print_stats(const FrameStats& stats) {
  std::fprintf(stderr, "  level %d, cpu %.2f ms, gpu %.2f ms:", stats.level, stats.cpu_ms, stats.gpu_total_ms);
  for (const auto& [name, ms] : stats.gpu_ms) std::fprintf(stderr, " %s %.2f", name.c_str(), ms);
  std::fprintf(
      stderr,
      "\n  slots filled %llu of %llu pixels marched, steps per marched pixel mean %.1f max %u, billboards %llu, "
      "pages resident %llu\n",
      static_cast<unsigned long long>(stats.slots_filled), static_cast<unsigned long long>(stats.marched_pixels),
      stats.mean_steps, stats.max_steps, static_cast<unsigned long long>(stats.billboards),
      static_cast<unsigned long long>(stats.pages_resident));
  std::fprintf(stderr,
               "  instances: %d drawn (%d found hidden, %d with the proxy's box), %d outside the frustum, %d skipped; "
               "filter pixels %llu\n",
               stats.instances_drawn, stats.instances_occluded, stats.instances_box_proxy, stats.instances_culled,
               stats.instances_skipped, static_cast<unsigned long long>(stats.filter_pixels));
  if (stats.streaming) {
    const StreamingStats& s = stats.stream;
    std::fprintf(stderr,
                 "  streaming: %.1f of %.1f MiB resident (%.2f MiB sent); levels requested %llu, uploaded %llu, "
                 "evicted %llu; lookup pages requested %llu, uploaded %llu, evicted %llu, resident %llu; pending "
                 "%llu (%llu in view); %d instances drawn coarser while their level streams in\n",
                 s.resident_bytes / 1048576.0, s.budget_bytes / 1048576.0, s.bytes_uploaded / 1048576.0,
                 static_cast<unsigned long long>(s.requested), static_cast<unsigned long long>(s.uploaded),
                 static_cast<unsigned long long>(s.evicted), static_cast<unsigned long long>(s.pages_requested),
                 static_cast<unsigned long long>(s.pages_uploaded), static_cast<unsigned long long>(s.pages_evicted),
                 static_cast<unsigned long long>(s.pages_resident), static_cast<unsigned long long>(s.pending),
                 static_cast<unsigned long long>(s.pending_in_view), s.instances_standing_in);
  }
  std::fprintf(stderr, "  gpu bytes:");
  for (const auto& [name, bytes] : stats.gpu_bytes)
    std::fprintf(stderr, " %s %.2f MiB", name.c_str(), bytes / 1048576.0);
  std::fprintf(stderr, "\n");
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 ? values[n / 2] : (values[n / 2 - 1] + values[n / 2]) / 2;
}

// `count` more renders of the same frame; their times replaced by the medians (counts are the same each time).
FrameStats median_of_repeats(Renderer& renderer, const Scene& scene, const Camera& camera, int count) {
  std::vector<FrameStats> runs;
  for (int i = 0; i < count; ++i) runs.push_back(renderer.render(scene, camera));
  FrameStats result = runs.back();
  auto median_over = [&](auto get) {
    std::vector<double> values;
    for (const FrameStats& run : runs) values.push_back(get(run));
    return median(values);
  };
  result.cpu_ms = median_over([](const FrameStats& s) { return s.cpu_ms; });
  result.gpu_total_ms = median_over([](const FrameStats& s) { return s.gpu_total_ms; });
  for (std::size_t p = 0; p < result.gpu_ms.size(); ++p)
    result.gpu_ms[p].second = median_over([p](const FrameStats& s) { return s.gpu_ms[p].second; });
  return result;
}

// A turntable of `frames` frames: the eye turns about the vertical axis through the target.
Camera turntable(const Camera& base, int frame, int frames) {
  if (frames <= 1) return base;
  Camera camera = base;
  const glm::dmat4 turn = glm::rotate(glm::dmat4(1), 2 * M_PI * frame / frames, glm::dvec3(0, 1, 0));
  camera.eye = base.target + glm::dvec3(turn * glm::dvec4(base.eye - base.target, 0));
  camera.up = glm::dvec3(turn * glm::dvec4(base.up, 0));
  return camera;
}

void run_render(const RenderOptions& o, const GlobalOptions& global) {
  RenderSettings settings = settings_from(o);
  const bool is_scene = is_scene_file(o.package);
  if (o.frames < 1) throw Error(ErrorKind::usage, "--frames must be at least 1");
  if (o.repeat < 1) throw Error(ErrorKind::usage, "--repeat must be at least 1");
  if (is_scene && (!o.reference.empty() || o.compare || settings.mode == RenderMode::mesh))
    throw Error(ErrorKind::usage, o.package +
                                      ": --reference, --compare and --mode mesh are for one package; a scene's "
                                      "meshes are drawn in every mode");
  if (settings.mode == RenderMode::mesh && o.reference.empty())
    throw Error(ErrorKind::usage, "--mode mesh draws the source triangles: give them with --reference MESHFILE");
  if (o.compare && o.reference.empty()) throw Error(ErrorKind::usage, "--compare needs --reference MESHFILE");
  if (!(o.fov > 0 && o.fov < 180)) throw Error(ErrorKind::usage, "--fov must be in (0, 180) degrees");
  const glm::dmat4 placement = glm::translate(glm::dmat4(1), parse_vector("--offset", o.offset));
  // A scene file is read (and its errors reported) before any GL work.
  std::optional<SceneDescription> description;
  if (is_scene) description = read_scene_file(o.package);
  // Refuse unwritable outputs before minutes of loading and rendering, and before any file is written.
  if (!o.no_image) check_image_path("-o", o.output, false);
  if (!o.aux.empty()) check_image_path("--aux", o.aux, true);

  tune_heap_for_rendering();  // streaming and llvmpipe churn the heap (tools/common/heap_settings.h)
  GlContext context;
  if (global.verbose)
    std::fprintf(stderr, "vxp render: %s, %s, OpenGL %s (EGL %s platform; sparse textures: %s)\n",
                 context.info().vendor.c_str(), context.info().renderer.c_str(), context.info().version.c_str(),
                 context.info().platform.c_str(), context.info().sparse_texture ? "yes" : "no");
  std::unique_ptr<LoadedScene> loaded;
  std::unique_ptr<VoxelObject> object;
  std::unique_ptr<MeshObject> reference;
  if (is_scene) {
    loaded = std::make_unique<LoadedScene>(std::move(*description));
  } else {
    object = std::make_unique<VoxelObject>(o.package, placement);
    if (!o.reference.empty()) reference = std::make_unique<MeshObject>(load_reference_mesh(o.reference), placement);
  }
  const SceneDescription* scene_file = loaded ? &loaded->description() : nullptr;
  if (scene_file) settings.ambient = scene_file->ambient;
  const int frames = o.frames_given || !scene_file || scene_file->path_frames == 0 ? o.frames : scene_file->path_frames;
  const Sphere bounds = loaded ? loaded->bounds() : object->source_bounds();

  // The camera: --eye/--target or an explicit --camera first, then the scene file's path or camera, then an
  // orbit around everything; a turntable over --frames unless the scene's path moves it.
  const bool explicit_camera = !o.eye.empty() || !o.target.empty() || o.camera_given;
  const bool scene_camera = !explicit_camera && scene_file && scene_file->camera_at(0);
  const glm::dvec3 offset = is_scene ? glm::dvec3(0) : glm::dvec3(placement[3]);
  Camera base;
  if (!o.eye.empty() || !o.target.empty()) {
    if (o.eye.empty()) throw Error(ErrorKind::usage, "--target needs --eye");
    base.eye = parse_vector("--eye", o.eye) + offset;
    base.target = o.target.empty() ? bounds.centre : parse_vector("--target", o.target) + offset;
    base.up = parse_vector("--up", o.up);
    base.fov_y_degrees = o.fov;
  } else if (!scene_camera) {
    base = parse_orbit("--camera", o.camera, bounds, o.fov);
  }
  auto camera_of = [&](int f) {
    if (scene_camera) return *scene_file->camera_at(f);
    // A scene that moves by itself is watched from a still camera.
    return scene_file && scene_file->dynamic() ? base : turntable(base, f, frames);
  };

  Renderer renderer(settings);
  // Streaming: the first frame drawn wholly at the wanted levels with nothing in view pending (pages ahead of
  // the view may be).
  int complete_at = -1;
  nlohmann::json report{{is_scene ? "scene" : "package", o.package},
                        {"mode", to_string(settings.mode)},
                        {"frames", nlohmann::json::array()}};
  for (int f = 0; f < frames; ++f) {
    const Camera camera = camera_of(f);
    Scene scene;
    if (loaded) {
      scene = loaded->at_frame(f);
      if (!scene_file->lights.empty()) renderer.settings().lights = loaded->view_lights(camera);
    } else if (settings.mode == RenderMode::mesh) {
      scene.meshes.push_back(reference.get());
    } else {
      scene.voxels.push_back(object.get());
    }
    renderer.settings().mode = settings.mode;
    FrameStats stats = renderer.render(scene, camera);
    if (o.repeat > 1) stats = median_of_repeats(renderer, scene, camera, o.repeat - 1);
    if (stats.streaming && complete_at < 0 && stats.stream.instances_standing_in == 0 &&
        stats.stream.pending_in_view == 0)
      complete_at = f;
    const FrameImages frame = renderer.read_back();
    std::filesystem::path image;
    nlohmann::json entry = nlohmann::json::object();
    if (!o.no_image) {
      image = frames > 1 ? numbered_path(o.output, f) : std::filesystem::path(o.output);
      write_colour_image(frame, image);
      entry["image"] = image.string();
    }
    if (!o.aux.empty()) {
      const std::filesystem::path aux = frames > 1 ? numbered_path(o.aux, f) : std::filesystem::path(o.aux);
      write_aux_exr(frame, aux);
      entry["aux"] = aux.string();
    }
    if (o.stats) entry["stats"] = frame_stats_json(stats);
    if (o.compare && settings.mode != RenderMode::mesh) {
      Scene reference_scene;
      reference_scene.meshes.push_back(reference.get());
      renderer.settings().mode = RenderMode::mesh;
      renderer.render(reference_scene, camera);
      const FrameImages reference_frame = renderer.read_back();
      const int level = stats.level >= 0 ? stats.level : static_cast<int>(object->levels().back());
      entry["comparison"] = to_json(compare_frames(frame, reference_frame, object->cell_size_world(level)));
    }
    if (!global.json && !o.json_lines && !global.quiet) {
      std::fprintf(stderr, "vxp render: frame %d of %d (%s) -> %s\n", f + 1, frames, to_string(settings.mode),
                   o.no_image ? "no image" : image.string().c_str());
      if (o.stats) print_stats(stats);
      if (entry.contains("comparison"))
        std::fprintf(stderr, "  versus the mesh: %s\n", entry["comparison"].dump().c_str());
    }
    if (o.json_lines) {
      // One line a frame, written as it is drawn and kept nowhere: a run of any length holds no report in memory.
      entry["frame"] = f;
      entry["rss_bytes"] = resident_bytes();
      std::cout << entry.dump() << std::endl;
    } else {
      report["frames"].push_back(entry);
    }
  }
  if (settings.gpu_budget_bytes > 0) {
    report["streaming_complete_at_frame"] = complete_at >= 0 ? nlohmann::json(complete_at) : nlohmann::json(nullptr);
    if (!global.json && !o.json_lines && !global.quiet) {
      if (complete_at >= 0)
        std::fprintf(stderr, "vxp render: streaming: every instance at its level from frame %d on\n", complete_at + 1);
      else
        std::fprintf(stderr, "vxp render: streaming: some instances were still drawn coarser at the last frame\n");
    }
  }
  if (o.json_lines) {
    report.erase("frames");
    report["frame_count"] = frames;
    std::cout << report.dump() << std::endl;
  } else if (global.json) {
    std::cout << report.dump(2) << "\n";
  }
}

}  // namespace

void add_render_command(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<RenderOptions>();
  CLI::App* sub = app.add_subcommand("render", "Render a package headless (EGL) to PNG/EXR");
  sub->add_option("package", o->package, "The .vxp package, or a scene file (.json, docs/SCENES.md)")->required();
  auto* output = sub->add_option("-o,--output", o->output, "Image to write (.png RGBA or .exr); numbered with --frames")
                     ->capture_default_str();
  auto* aux = sub->add_option("--aux", o->aux, "Also write depth, normal, albedo and coverage as a float EXR");
  sub->add_flag("--no-image", o->no_image,
                "Write no image: the statistics (--stats), the comparison and the report only (no PNG/EXR support "
                "needed, as in the GPU bundle)")
      ->excludes(output)
      ->excludes(aux);
  sub->add_option("--size", o->size, "Image size WxH")->capture_default_str();
  sub->add_option("--fov", o->fov, "Vertical field of view, degrees")->capture_default_str();
  sub->add_option("--camera", o->camera,
                  "orbit:YAW,PITCH[,DIST] around the object (degrees; DIST in bounding radii, default: fit)")
      ->capture_default_str();
  sub->add_option("--eye", o->eye, "Eye X,Y,Z in the package's object coordinates (instead of --camera)");
  sub->add_option("--target", o->target, "Target X,Y,Z (default: the object's centre)");
  sub->add_option("--up", o->up, "Up X,Y,Z")->capture_default_str();
  sub->add_option("--frames", o->frames, "Turntable of N frames about the vertical axis")->capture_default_str();
  sub->add_option("--mode", o->mode, "ssbvb, points, raytrace or mesh (needs --reference)")->capture_default_str();
  sub->add_option("--lod", o->lod, "Level to draw, or auto (cells about a pixel at the nearest point)")
      ->capture_default_str();
  sub->add_option("--lookup", o->lookup, "Lookup back end: auto, sparse or paged")->capture_default_str();
  sub->add_option("--billboards", o->billboards,
                  "ssbvb: draw the filled slots (compacted by the filter) or all W x H slots (the paper's draw)")
      ->capture_default_str();
  sub->add_option("--billboards-via", o->billboards_via,
                  "How billboards are drawn: auto (what was measured fastest on this driver), gs (the paper's geometry "
                  "shader), sprites, pull (quads from the vertex shader) or slots (ssbvb: a fragment per slot)")
      ->capture_default_str();
  sub->add_option("--reference", o->reference, "The source mesh (for --mode mesh and --compare)");
  sub->add_flag("--compare", o->compare, "Also render --reference from the same camera and report the error");
  sub->add_option("--smooth", o->smooth, "Screen-space normal smoothing: on or off")->capture_default_str();
  sub->add_option("--smooth-max", o->smooth_max, "MaxI of the paper's Eq. 1: tap spacing in pixels up close")
      ->capture_default_str();
  sub->add_option("--smooth-min-dist", o->smooth_min_distance, "MinDist of Eq. 1, in bounding radii")
      ->capture_default_str();
  sub->add_option("--shading", o->shading, "lambert or blinn-phong")->capture_default_str();
  sub->add_option("--background", o->background, "Background R,G,B in [0,1] (sRGB); PNG alpha is 0 there")
      ->capture_default_str();
  sub->add_option("--offset", o->offset, "Place the object at this world offset X,Y,Z (precision checks)")
      ->capture_default_str();
  sub->add_option("--skip-below", o->skip_below,
                  "Skip instances whose bounding sphere is smaller on screen than this many pixels (0: draw all)")
      ->capture_default_str();
  sub->add_option("--occlusion", o->occlusion,
                  "on: instances are drawn nearest first and a proxy pixel behind what is drawn starts no march")
      ->capture_default_str();
  sub->add_option("--proxy", o->proxy,
                  "ssbvb: level: the pre-pass draws the proxy of the level drawn (a package's level_proxy_mesh); "
                  "object: the whole object's one proxy for every level")
      ->capture_default_str();
  sub->add_option("--surface-slab", o->surface_slab,
                  "Voxel modes: a ray sees a voxel only within this many cells of its surface plane (levels with "
                  "surface offsets); 0: the whole cube")
      ->capture_default_str();
  sub->add_option("--gpu-budget", o->gpu_budget_mb,
                  "Stream under this GPU memory budget, MB: levels' points, and lookup tables page by page, only "
                  "the pages in or near the view (0: no streaming; ssbvb and points modes)")
      ->capture_default_str();
  sub->add_option("--upload-budget", o->upload_budget_mb, "With --gpu-budget: MB uploaded per frame at most")
      ->capture_default_str();
  sub->add_flag("--stats", o->stats, "GPU time per pass, CPU time, SSBVB and march counts, GPU memory");
  sub->add_option("--pass-timing", o->pass_timing,
                  "--stats: time passes with GPU timestamp queries, or on the CPU with a glFinish around each "
                  "(finish: for llvmpipe, whose timestamps do not split a frame)")
      ->capture_default_str();
  sub->add_flag("--json-lines", o->json_lines,
                "Print each frame's report (as --json has it, plus frame and rss_bytes) as one JSON line when it is "
                "drawn, then a line with the rest; for long runs (scripts/soak)");
  sub->add_option("--repeat", o->repeat,
                  "Render each frame N times; --stats reports the median of each time over repeats 2..N (the "
                  "first pays for shader compilation and uploads)")
      ->capture_default_str();
  sub->callback([o, sub, &global] {
    o->camera_given = sub->count("--camera") > 0;
    o->frames_given = sub->count("--frames") > 0;
    run_render(*o, global);
  });
}

}  // namespace vxp::cli
