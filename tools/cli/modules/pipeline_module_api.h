// The pipeline module (vxp-pipeline.so): the offline stages' subcommands, which link OpenVDB (its library alone
// costs about 100 ms to load) and the stages over it. The front end loads it only when the command line names one
// of kPipelineCommands (or asks for the full --help), then lets it register its subcommands on the app.
#pragma once

#include <array>
#include <string_view>

#include "module_loader.h"
#include "tools/cli/command.h"

namespace vxp::modules {

struct PipelineModule {
  // Bump when a field below, or GlobalOptions (tools/cli/command.h), changes.
  static constexpr std::uint32_t kAbi = 1;
  ModuleHeader header;
  // Registers every command of kPipelineCommands on `app`.
  void (*add_commands)(CLI::App& app, const cli::GlobalOptions& global);
};

inline constexpr ModuleSpec kPipelineModule{
    "vxp-pipeline.so", "vxp_pipeline_module",
    "the offline stages (voxelize, build-svo, extract-lod-points, bake-lookup, simplify-proxy, convert, batch; "
    "OpenVDB)",
    PipelineModule::kAbi, sizeof(PipelineModule)};

// The subcommands the module registers: the front end dispatches on these names before it loads anything.
inline constexpr std::array<std::string_view, 7> kPipelineCommands{
    "voxelize", "build-svo", "extract-lod-points", "bake-lookup", "simplify-proxy", "convert", "batch"};

}  // namespace vxp::modules
