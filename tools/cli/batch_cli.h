// What `vxp convert` and `vxp batch` share on the command line: the conversion options, and the
// summary of a batch.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "command.h"
#include "tools/batch/manifest.h"

namespace vxp::cli {

struct ConversionCliOptions {
  std::uint32_t level = 0;  // 0: not given (a manifest may give it per item)
  std::string texture, page_size = "16", codec = "zstd";
  std::uint32_t block_size = 4;
  ProxyOptions proxy;
};
// --level, --texture, --codec, --page-size, --block-size, --proxy-*.
void add_conversion_options(CLI::App& sub, ConversionCliOptions& options);
// The parameters, or nullopt when --level was not given. Throws vxp::Error (usage) for a bad page size.
std::optional<ConversionParameters> conversion_parameters(const ConversionCliOptions& options);

// One line per finished item on stderr: "[3/8] done     mesh.obj   0.41 s   61 MiB".
void print_item_line(const BatchItem& item, std::size_t finished, std::size_t total);
// The summary: --json prints batch_summary() (with `extra` merged in) on stdout; otherwise, unless
// --quiet, the counts and each failed or interrupted item with its error on stderr.
void print_batch_summary(const std::filesystem::path& outdir, const std::vector<BatchItem>& items,
                         const nlohmann::json& extra, const GlobalOptions& global);
// Throws vxp::Error (bad_input, exit code 2) naming how many items failed, if any did.
void fail_if_any_failed(const std::vector<BatchItem>& items);

}  // namespace vxp::cli
