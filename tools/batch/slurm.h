// The batch on a Slurm cluster: the manifest's items as one `sbatch --array` job whose tasks each run
// their items one after another with `vxp convert --manifest OUTDIR/manifest.jsonl --item I` (the command a
// local batch runs). OUTDIR must be on a file system that every node sees at the same path. Slurm's own
// commands (sbatch, squeue, sacct, scancel) do the scheduling; nothing here schedules.
//
// OUTDIR/slurm/ holds the sbatch script of each submission (submit-N.sh), Slurm's log of each task
// (task-JOBID_TASK.log: what the script printed; the conversions log to OUTDIR/logs/), the options of the
// last submission (options.json, reused by resume) and one line per submission (submissions.jsonl).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "manifest.h"

namespace vxp {

struct SlurmOptions {
  std::string partition, account, time, mem;  // passed to sbatch as given; empty: the cluster's default
  std::size_t chunk = 1;                      // items per array task
  unsigned cpus_per_task = 0;                 // sbatch --cpus-per-task and the tasks' --threads; 0: default
  std::size_t max_running = 0;                // the array's %N throttle; 0: none
  std::string job_name = "vxp-batch";
  std::filesystem::path vxp;                  // the vxp binary the tasks run (same path on the nodes)
  std::vector<std::string> sbatch_arguments;  // more #SBATCH options, e.g. --qos=short
  bool force = false;                         // the tasks convert even up-to-date items
};
nlohmann::json to_json(const SlurmOptions& options);
SlurmOptions slurm_options_from_json(const nlohmann::json& json);

struct SlurmSubmission {
  std::string job_id;
  std::filesystem::path script;
  std::vector<std::vector<std::size_t>> tasks;  // item indices of each array task
};

// Submits the items numbered `which` (ascending) as one array job of ceil(n / chunk) tasks, marks them
// queued (job "JOBID_TASK", earlier results dropped) and rewrites the manifest. Throws vxp::Error:
// environment when sbatch is missing or refuses the job (with sbatch's message).
SlurmSubmission submit_slurm_array(const std::filesystem::path& outdir, std::vector<BatchItem>& items,
                                   const std::vector<std::size_t>& which, const SlurmOptions& options);

// Brings the items up to date with their result files and with Slurm (squeue first, then the results,
// so that a task that ends in between reads as finished): an item without a final result whose task is
// pending or running is queued or running; one whose task has ended is interrupted, with the task's
// state from sacct where accounting is enabled. Rewrites the manifest. Returns Slurm's messages, if any
// command failed (the statuses are then from the result files alone).
std::string refresh_slurm_status(const std::filesystem::path& outdir, std::vector<BatchItem>& items);

// What `vxp batch resume` submits: the items that are pending, interrupted or (with `failed`) failed;
// items still queued or running are left to their tasks.
std::vector<std::size_t> unfinished_items(const std::vector<BatchItem>& items, bool failed);

std::filesystem::path slurm_options_path(const std::filesystem::path& outdir);

}  // namespace vxp
