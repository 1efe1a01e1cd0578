// vxp convert: every offline stage in order, mesh to .vxp package.
#include <tbb/global_control.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>

#include "command.h"
#include "stage_options.h"
#include "tools/common/progress.h"
#include "tools/inspect/inspect.h"
#include "tools/mesh_import/mesh_import.h"
#include "tools/svo/package_stages.h"
#include "vxp/formats/error.h"
#include "vxp/formats/package_reader.h"

namespace vxp::cli {

void add_convert_command(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    std::string input, output, texture, page_size = "16", codec = "zstd";
    std::uint32_t level = 0, block_size = 4;
    unsigned threads = 0;
    ProxyOptions proxy;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "convert", "Mesh to .vxp package: voxelize, build-svo, extract-lod-points, bake-lookup, simplify-proxy");
  sub->add_option("input", o->input, "Mesh: .obj .ply .stl .off .gltf .glb")->required();
  sub->add_option("-o,--output", o->output, "The package to write (.vxp)")->required();
  sub->add_option("--level", o->level, "Finest level L: 2^L voxels along the longest side")
      ->required()
      ->check(CLI::Range(1, 16));
  sub->add_option("--texture", o->texture, "Base-colour texture for a mesh whose file names none");
  sub->add_option("--codec", o->codec, "Codec of the point sections")->check(CLI::IsMember({"none", "zstd"}));
  add_page_size_options(*sub, o->page_size, o->block_size);
  add_proxy_options(*sub, o->proxy);
  sub->add_option("--threads", o->threads, "Worker threads (default: all cores)")->check(CLI::Range(1, 1024));

  sub->callback([o, &global] {
    std::unique_ptr<tbb::global_control> threads;
    if (o->threads > 0)
      threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, o->threads);
    ConvertOptions options;
    options.lookup = lookup_options(o->page_size, o->block_size);  // refuse a bad page size before the work
    options.points_codec = *pkg::codec_from_name(o->codec);
    options.proxy = o->proxy;
    const auto start = std::chrono::steady_clock::now();
    auto since = [](std::chrono::steady_clock::time_point t) {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
    };

    nlohmann::json stages = nlohmann::json::array();
    ImportOptions import_options;
    import_options.texture = o->texture;
    const TriangleSoup soup = import_mesh(o->input, import_options);
    if (!global.quiet && !global.json)
      for (const auto& warning : soup.warnings) std::fprintf(stderr, "vxp: warning: %s\n", warning.c_str());
    stages.push_back({{"stage", "import"}, {"seconds", since(start)}, {"peak_rss_bytes_after", peak_rss_bytes()}});

    auto t = std::chrono::steady_clock::now();
    VoxelGridSet grids;
    {
      Progress progress("voxelize", soup.triangle_count(), global.show_progress());
      VoxelizeOptions voxelize_options;
      voxelize_options.level = o->level;
      voxelize_options.progress = &progress;
      grids = voxelize(soup, voxelize_options, o->input);
      grids.parameters["texture"] = o->texture;
    }
    stages.push_back({{"stage", "voxelize"}, {"seconds", since(t)}, {"peak_rss_bytes_after", peak_rss_bytes()}});

    t = std::chrono::steady_clock::now();
    const SparseVoxelOctree svo = octree_of(grids);
    const Metadata metadata = package_metadata(grids);
    grids = VoxelGridSet{};  // the grids are no longer needed: free them before the package is written
    stages.push_back({{"stage", "octree"}, {"seconds", since(t)}, {"peak_rss_bytes_after", peak_rss_bytes()}});
    for (auto& stage : write_converted_package(svo, metadata, options, o->output)) stages.push_back(stage);

    const PackageReader reader(o->output);
    nlohmann::json summary = inspect_package(reader);
    const std::uint64_t voxels = svo.voxel_count(svo.finest_level);
    const nlohmann::json result = {
        {"input", o->input},
        {"output", o->output},
        {"level", o->level},
        {"triangles", soup.triangle_count()},
        {"voxels", voxels},
        {"package_bytes", reader.file_size()},
        {"bytes_per_finest_voxel", voxels ? double(reader.file_size()) / double(voxels) : 0.0},
        {"seconds", since(start)},
        {"peak_rss_bytes", peak_rss_bytes()},
        {"stages", stages},
        {"levels", summary["levels"]},
    };
    if (global.json) {
      std::cout << result.dump(2) << "\n";
    } else if (!global.quiet) {
      for (const auto& s : stages)
        std::fprintf(stderr, "  %-20s %8.2f s   peak RSS %7.0f MiB\n", s["stage"].get<std::string>().c_str(),
                     s["seconds"].get<double>(), s["peak_rss_bytes_after"].get<double>() / 1048576.0);
      std::fprintf(stderr,
                   "converted %s: %llu voxels at level %u, %.2f MiB (%.2f bytes per finest voxel) in %.2f s: %s\n",
                   o->input.c_str(), static_cast<unsigned long long>(voxels), o->level, reader.file_size() / 1048576.0,
                   result["bytes_per_finest_voxel"].get<double>(), result["seconds"].get<double>(), o->output.c_str());
    }
  });
}

}  // namespace vxp::cli
