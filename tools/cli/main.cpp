// vxp: the command line of the voxel package toolchain. Exit codes (README): 0 success, 1 usage,
// 2 bad input, 3 environment.
//
// The front end holds the light commands (inspect, render, bench) and loads the pipeline module, which links
// OpenVDB, only for the offline stages' commands (modules/module_loader.h): `vxp --version`, `vxp inspect` and
// `vxp render` of a package start without it.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <new>
#include <string_view>

#include "command.h"
#include "modules/pipeline_module_api.h"
#include "vxp/formats/error.h"
#include "vxp/version.h"

namespace {

// What the command line needs loaded, read before anything is parsed: the first argument that is not an option
// names the subcommand (the global options take no values). The full --help lists every command.
enum class Needs { core, pipeline, everything_for_help };

Needs needs_of(int argc, char** argv) {
  bool help = false;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "--") break;
    if (!arg.empty() && arg[0] == '-') {
      help = help || arg == "-h" || arg == "--help";
      continue;
    }
    const auto& names = vxp::modules::kPipelineCommands;
    return std::find(names.begin(), names.end(), arg) != names.end() ? Needs::pipeline : Needs::core;
  }
  return help ? Needs::everything_for_help : Needs::core;
}

void load_pipeline_commands(CLI::App& app, const vxp::cli::GlobalOptions& global) {
#ifdef VXP_LINKED_MODULES
  vxp::cli::add_pipeline_commands(app, global);  // a sanitizer build: every command linked in
#else
  const auto& module =
      reinterpret_cast<const vxp::modules::PipelineModule&>(vxp::modules::load_module(vxp::modules::kPipelineModule));
  module.add_commands(app, global);
#endif
}

}  // namespace

int main(int argc, char** argv) {
  using namespace vxp::cli;
  CLI::App app{"vxp " VXP_VERSION_STRING
               ": voxel packages for Screen Space Billboard Voxel Buffer rendering (Jablonski & Martyn, WSCG 2016)"};
  app.name("vxp");
  app.require_subcommand(1);
  app.fallthrough();  // global options are accepted after the subcommand name too
  app.set_version_flag("--version", VXP_VERSION_STRING);
  GlobalOptions global;
  app.add_flag("--json", global.json, "Print the result as JSON on stdout");
  app.add_flag("-q,--quiet", global.quiet, "No progress bars or notes on stderr");
  app.add_flag("-v,--verbose", global.verbose, "More detail on stderr");

  try {
    switch (needs_of(argc, argv)) {
      case Needs::pipeline:
        load_pipeline_commands(app, global);
        break;
      case Needs::everything_for_help:
        // Help without the module still lists the front end's commands, and says what is missing.
        try {
          load_pipeline_commands(app, global);
        } catch (const vxp::Error& e) {
          app.footer(std::string("Not available here: ") + e.what());
        }
        break;
      case Needs::core:
        break;
    }
    add_inspect_command(app, global);
    add_render_command(app, global);
    add_bench_command(app, global);
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return static_cast<int>(vxp::ErrorKind::usage);
  } catch (const vxp::Error& e) {
    std::fprintf(stderr, "vxp: error: %s\n", e.what());
    return static_cast<int>(e.kind());
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "vxp: error: out of memory\n");
    return static_cast<int>(vxp::ErrorKind::environment);
  } catch (const std::exception& e) {
    // A library threw something that is not ours: report it as an environment problem, never crash.
    std::fprintf(stderr, "vxp: error: %s\n", e.what());
    return static_cast<int>(vxp::ErrorKind::environment);
  }
  return 0;
}
