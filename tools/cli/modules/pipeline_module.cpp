// vxp-pipeline.so's entry point: the registration of the offline stages' subcommands (pipeline_commands.cpp over
// tools/cli/command_*.cpp, the files the front end once linked) for the front end's app.
#include "pipeline_module_api.h"

extern "C" __attribute__((visibility("default"))) const vxp::modules::ModuleHeader* vxp_pipeline_module() {
  using vxp::modules::PipelineModule;
  static const PipelineModule table{{PipelineModule::kAbi, sizeof(PipelineModule)}, &vxp::cli::add_pipeline_commands};
  return &table.header;
}
