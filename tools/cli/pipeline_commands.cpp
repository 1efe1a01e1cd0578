// The offline stages' subcommands as one registration: what vxp-pipeline.so's table offers the front end, and
// what a sanitizer build of vxp (every command linked in, tools/CMakeLists.txt) calls directly.
#include "command.h"

namespace vxp::cli {

void add_pipeline_commands(CLI::App& app, const GlobalOptions& global) {
  add_voxelize_command(app, global);
  add_build_svo_command(app, global);
  add_extract_lod_points_command(app, global);
  add_bake_lookup_command(app, global);
  add_simplify_proxy_command(app, global);
  add_convert_command(app, global);
  add_batch_command(app, global);
}

}  // namespace vxp::cli
