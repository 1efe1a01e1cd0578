// vxp voxelize: conservative surface voxelization of a mesh into an OpenVDB file (normal, uv, albedo, material).
#include <tbb/global_control.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>

#include "command.h"
#include "tools/common/interrupt.h"
#include "tools/common/progress.h"
#include "tools/mesh_import/mesh_import.h"
#include "tools/voxelize/voxelize.h"
#include "vxp/formats/error.h"

namespace vxp::cli {

namespace {

struct Options {
  std::string input;
  std::string output;
  std::uint32_t level = 0;
  std::string texture;
  bool solid = false;
  unsigned threads = 0;
};

void run_voxelize(const Options& o, const GlobalOptions& global) {
  if (o.solid && o.level > static_cast<std::uint32_t>(kMaxSolidLevel))
    throw Error(ErrorKind::usage, "--solid works up to --level " + std::to_string(kMaxSolidLevel));
  std::unique_ptr<tbb::global_control> threads;
  if (o.threads > 0)
    threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, o.threads);
  const auto start = std::chrono::steady_clock::now();

  ImportOptions import_options;
  import_options.texture = o.texture;
  const TriangleSoup soup = import_mesh(o.input, import_options);
  if (!global.quiet && !global.json)
    for (const auto& warning : soup.warnings) std::fprintf(stderr, "vxp: warning: %s\n", warning.c_str());

  const double import_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  Progress progress("voxelize", soup.triangle_count(), global.show_progress());
  VoxelizeOptions voxelize_options;
  voxelize_options.level = o.level;
  voxelize_options.progress = &progress;
  voxelize_options.solid = o.solid;
  VoxelizeStats stats;
  VoxelGridSet grids = voxelize(soup, voxelize_options, o.input, &stats);
  progress.finish();
  const double voxelize_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() - import_seconds;
  grids.parameters["texture"] = o.texture;
  write_voxel_vdb(o.output, grids);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  if (!global.quiet && !global.json) {
    if (stats.skipped_non_finite > 0)
      std::fprintf(stderr, "vxp: warning: %s: %llu triangles with NaN or Inf coordinates skipped\n", o.input.c_str(),
                   static_cast<unsigned long long>(stats.skipped_non_finite));
    if (global.verbose && stats.skipped_degenerate > 0)
      std::fprintf(stderr, "vxp: note: %llu zero-area triangles skipped\n",
                   static_cast<unsigned long long>(stats.skipped_degenerate));
  }
  const nlohmann::json result = {
      {"input", o.input},
      {"output", o.output},
      {"level", o.level},
      {"triangles", stats.triangles},
      {"skipped_non_finite_triangles", stats.skipped_non_finite},
      {"skipped_degenerate_triangles", stats.skipped_degenerate},
      {"missing_textures", soup.stats.missing_textures},
      {"skipped_non_triangle_primitives", soup.stats.non_triangle_primitives},
      {"voxels", stats.voxels},
      {"thin_sheet_voxels", stats.thin_sheet_voxels},
      {"interior_voxels", stats.interior_voxels},
      {"leaf_nodes", stats.leaf_nodes},
      {"voxel_size", grids.grid.voxel_size},
      {"origin", grids.grid.origin},
      {"seconds", seconds},
      {"import_seconds", import_seconds},
      {"voxelize_seconds", voxelize_seconds},
      {"write_seconds", seconds - import_seconds - voxelize_seconds},
      {"peak_rss_bytes", peak_rss_bytes()},
      {"warnings", soup.warnings},
  };
  if (global.json) {
    std::cout << result.dump(2) << "\n";
  } else if (!global.quiet) {
    std::fprintf(stderr, "voxelized %llu triangles into %llu voxels at level %u in %.2f s (peak RSS %.0f MiB): %s\n",
                 static_cast<unsigned long long>(stats.triangles), static_cast<unsigned long long>(stats.voxels),
                 o.level, seconds, peak_rss_bytes() / 1048576.0, o.output.c_str());
  }
}

}  // namespace

void add_voxelize_command(CLI::App& app, const GlobalOptions& global) {
  auto options = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("voxelize", "Conservative surface voxelization of a mesh into an OpenVDB file");
  sub->add_option("input", options->input, "Mesh: .obj .ply .stl .off .gltf .glb (Draco-compressed glTF too)")
      ->required();
  sub->add_option("-o,--output", options->output, "The OpenVDB file to write (.vdb)")->required();
  sub->add_option("--level", options->level, "Finest level L: 2^L voxels along the longest side of the padded bounds")
      ->required()
      ->check(CLI::Range(1, 16));
  sub->add_option("--texture", options->texture, "Base-colour texture for a mesh whose file names none");
  sub->add_flag("--solid", options->solid,
                "Also set the voxels enclosed by the surface (flooded from outside; up to level 10)");
  sub->add_option("--threads", options->threads, "Worker threads (default: all cores)")->check(CLI::Range(1, 1024));

  sub->callback([options, &global] { run_interruptible([&] { run_voxelize(*options, global); }); });
}

}  // namespace vxp::cli
