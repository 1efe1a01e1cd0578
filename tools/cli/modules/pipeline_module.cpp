// vxp-pipeline.so's entry point: registers the offline stages' subcommands (tools/cli/command_*.cpp, the same
// files the front end once linked) on the front end's app.
#include "pipeline_module_api.h"

namespace {

void add_commands(CLI::App& app, const vxp::cli::GlobalOptions& global) {
  using namespace vxp::cli;
  add_voxelize_command(app, global);
  add_build_svo_command(app, global);
  add_extract_lod_points_command(app, global);
  add_bake_lookup_command(app, global);
  add_simplify_proxy_command(app, global);
  add_convert_command(app, global);
  add_batch_command(app, global);
}

}  // namespace

extern "C" __attribute__((visibility("default"))) const vxp::modules::ModuleHeader* vxp_pipeline_module() {
  using vxp::modules::PipelineModule;
  static const PipelineModule table{{PipelineModule::kAbi, sizeof(PipelineModule)}, &add_commands};
  return &table.header;
}
