// vxp: the command line of the voxel package toolchain. Exit codes (README): 0 success, 1 usage,
// 2 bad input, 3 environment.
#include <cstdio>
#include <exception>
#include <new>

#include "command.h"
#include "tools/common/progress.h"
#include "vxp/formats/error.h"
#include "vxp/version.h"

namespace vxp::cli {

bool GlobalOptions::show_progress() const { return !quiet && !json && Progress::stderr_is_terminal(); }

}  // namespace vxp::cli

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

  add_voxelize_command(app, global);
  add_build_svo_command(app, global);
  add_extract_lod_points_command(app, global);
  add_bake_lookup_command(app, global);
  add_simplify_proxy_command(app, global);
  add_convert_command(app, global);
  add_batch_command(app, global);
  add_inspect_command(app, global);
  add_render_command(app, global);
  add_bench_command(app, global);

  try {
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
