// How the `vxp` subcommands plug into the CLI: each lives in its own command_<name>.cpp and registers
// itself on the app with add_<name>_command(). A subcommand's callback throws vxp::Error on failure;
// main() turns the error's kind into the exit code and prints its message.
#pragma once

#include <CLI/CLI.hpp>

namespace vxp::cli {

// Options shared by every subcommand (given before or after the subcommand name).
struct GlobalOptions {
  bool json = false;     // machine-readable result on stdout
  bool quiet = false;    // no progress bars, no notes on stderr
  bool verbose = false;  // more detail on stderr
  // Progress bars are drawn when stderr is a terminal and --quiet is not given.
  bool show_progress() const;
};

void add_voxelize_command(CLI::App& app, const GlobalOptions& global);
void add_build_svo_command(CLI::App& app, const GlobalOptions& global);
void add_extract_lod_points_command(CLI::App& app, const GlobalOptions& global);
void add_bake_lookup_command(CLI::App& app, const GlobalOptions& global);
void add_simplify_proxy_command(CLI::App& app, const GlobalOptions& global);
void add_convert_command(CLI::App& app, const GlobalOptions& global);
void add_batch_command(CLI::App& app, const GlobalOptions& global);
void add_inspect_command(CLI::App& app, const GlobalOptions& global);
void add_render_command(CLI::App& app, const GlobalOptions& global);
void add_bench_command(CLI::App& app, const GlobalOptions& global);
// voxelize, build-svo, extract-lod-points, bake-lookup, simplify-proxy, convert and batch (pipeline_commands.cpp):
// in vxp-pipeline.so (modules/pipeline_module_api.h), or linked into vxp in a sanitizer build.
void add_pipeline_commands(CLI::App& app, const GlobalOptions& global);

}  // namespace vxp::cli
