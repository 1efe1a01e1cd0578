// One item of a batch, run in this process: what `vxp convert --manifest OUTDIR/manifest.jsonl --item I`
// does, in a local batch's child process and in a Slurm array task alike.
#pragma once

#include <filesystem>
#include <string>

#include "manifest.h"

namespace vxp {

struct BatchTaskOptions {
  bool force = false;         // convert even if the package is up to date
  std::string job = "local";  // recorded in the result: "local", or the Slurm task "JOBID_TASK"
  bool show_progress = false;
};

// Removes temporaries that a killed earlier run of this item left beside its output, skips the item if
// its package is up to date (stale_reason), else converts it (convert_mesh). The result file is written
// when the item starts (running, with job and host) and when it ends (done, skipped or failed with the
// message). A failed conversion is a result, not an exception: this returns the final item. Messages
// (warnings, stage times, the error) go to stderr, which the caller points at the item's log.
BatchItem run_batch_item(const std::filesystem::path& outdir, BatchItem item, const BatchTaskOptions& options);

// Points this process's stderr at the end of the item's log file (created with its folder), after a
// header line naming the item, the job, the host and the time. Throws vxp::Error (environment).
void redirect_stderr_to_log(const BatchItem& item, const std::string& job);

// This machine's host name.
std::string host_name();

}  // namespace vxp
