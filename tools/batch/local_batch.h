// The local batch: `vxp convert IN... -o OUTDIR/ -j N`. Every item runs in a process of its own, the same
// command a Slurm array task runs (`vxp convert --manifest OUTDIR/manifest.jsonl --item I`), N at a time:
// one input that crashes or runs out of memory cannot take the others down, and each item's peak memory
// is its own. Each conversion is itself parallel (TBB) inside its process.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "manifest.h"

namespace vxp {

struct LocalBatchOptions {
  unsigned jobs = 1;                        // conversions at a time
  std::filesystem::path vxp;                // the vxp binary that runs an item; empty: this process's own
  std::vector<std::string> item_arguments;  // added to each item's command line (e.g. --threads 2)
  bool force = false;                       // convert even the items whose package is up to date
  std::function<void(const BatchItem& item, std::size_t finished, std::size_t total)> on_result = {};
};

// Writes OUTDIR/manifest.jsonl for `items` (dropping results of earlier batches), marks the items whose
// package is up to date skipped (checked here, without starting a process), runs the others, and
// rewrites the manifest atomically after each result. A failing item is recorded (failed, with the
// message from its result, or how its process ended) and the batch goes on. Returns the final items.
// Throws vxp::Error (environment) only when OUTDIR cannot be written or no process can be started.
std::vector<BatchItem> run_local_batch(const std::filesystem::path& outdir, std::vector<BatchItem> items,
                                       const LocalBatchOptions& options);

}  // namespace vxp
