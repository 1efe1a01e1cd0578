// vxp build-svo, extract-lod-points, bake-lookup, simplify-proxy: the package stages, each rewriting only
// its own sections of the package.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>

#include "command.h"
#include "stage_options.h"
#include "tools/common/interrupt.h"
#include "tools/svo/package_stages.h"
#include "vxp/formats/error.h"

namespace vxp::cli {

namespace {

void report(const GlobalOptions& global, nlohmann::json result, std::chrono::steady_clock::time_point start,
            const std::string& package) {
  result["package"] = package;
  result["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result["peak_rss_bytes"] = peak_rss_bytes();
  if (global.json) {
    std::cout << result.dump(2) << "\n";
  } else if (!global.quiet) {
    std::uint64_t bytes = 0;
    for (auto& [label, size] : result["sections"].items()) bytes += size.get<std::uint64_t>();
    std::fprintf(stderr, "%s: wrote %zu sections (%.2f MiB) in %.2f s: %s\n",
                 result["stage"].get<std::string>().c_str(), result["sections"].size(), bytes / 1048576.0,
                 result["seconds"].get<double>(), package.c_str());
  }
}

}  // namespace

void add_build_svo_command(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    std::string input, package;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("build-svo", "Build the sparse voxel octree (levels 0..L) of a voxelized mesh");
  sub->add_option("input", o->input, "The voxelize output (.vdb)")->required();
  sub->add_option("-o,--output", o->package, "The package to create or update (.vxp)")->required();
  sub->callback([o, &global] {
    run_interruptible([&] {
      const auto start = std::chrono::steady_clock::now();
      const VoxelGridSet grids = read_voxel_vdb(o->input);
      report(global, run_build_svo(octree_of(grids), package_metadata(grids), o->package), start, o->package);
    });
  });
}

void add_extract_lod_points_command(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    std::string input, package, codec = "zstd";
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("extract-lod-points", "Write the voxel point cloud of every level (paper 4.1)");
  sub->add_option("input", o->input, "The voxelize output (.vdb)")->required();
  sub->add_option("-o,--output", o->package, "The package to create or update (.vxp)")->required();
  sub->add_option("--codec", o->codec, "Codec of the point sections")->check(CLI::IsMember({"none", "zstd"}));
  sub->callback([o, &global] {
    run_interruptible([&] {
      const auto start = std::chrono::steady_clock::now();
      const VoxelGridSet grids = read_voxel_vdb(o->input);
      report(global,
             run_extract_lod_points(octree_of(grids), package_metadata(grids), *pkg::codec_from_name(o->codec),
                                    o->package, kDefaultNormalBits, grids.materials),
             start, o->package);
    });
  });
}

void add_bake_lookup_command(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    std::string package, page_size = "16";
    std::uint32_t block_size = 4;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("bake-lookup", "Bake the paged lookup table (cell -> point id) of every level");
  sub->add_option("package", o->package, "The package (.vxp) with lod_points; updated in place")->required();
  add_page_size_options(*sub, o->page_size, o->block_size);
  sub->callback([o, &global] {
    run_interruptible([&] {
      const auto start = std::chrono::steady_clock::now();
      report(global, run_bake_lookup(o->package, lookup_options(o->page_size, o->block_size)), start, o->package);
    });
  });
}

void add_simplify_proxy_command(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    std::string package;
    ProxyOptions proxy;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("simplify-proxy", "Build the simplified proxy mesh that encloses every voxel");
  sub->add_option("package", o->package, "The package (.vxp) with lod_points; updated in place")->required();
  add_proxy_options(*sub, o->proxy);
  sub->callback([o, &global] {
    run_interruptible([&] {
      const auto start = std::chrono::steady_clock::now();
      report(global, run_simplify_proxy(o->package, o->proxy), start, o->package);
    });
  });
}

}  // namespace vxp::cli
