// The manifest of a batch: the work (one item per input: input, output, parameters) and, after a run, what
// became of each item. One JSON object per line (JSON Lines) in OUTDIR/manifest.jsonl. The local batch
// (`vxp convert IN... -o OUTDIR/ -j N`) and the Slurm path (`vxp batch submit`) write the same manifest,
// and both run an item the same way: `vxp convert --manifest OUTDIR/manifest.jsonl --item I`, which writes
// the item's result to OUTDIR/results/I.json (one file per item, so tasks on many nodes never write the same
// file) and its messages to OUTDIR/logs/. Whoever reads the results back folds them into the manifest.
//
// Layout of OUTDIR:
//   manifest.jsonl        the items, rewritten atomically (temporary file + rename) as results come in
//   results/NNNNNN.json   the latest result of item N, written atomically by the process that ran it
//   logs/NNNNNN-STEM.log  the messages of each run of item N (appended)
//   slurm/                sbatch scripts, Slurm's own task logs, submissions.jsonl (vxp batch)
//   STEM.vxp              the packages (unless the manifest names other outputs)
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tools/convert/provenance.h"

namespace vxp {

enum class ItemStatus {
  pending,      // not run yet
  queued,       // submitted to Slurm, not started
  running,      // a process is converting it
  done,         // converted: the package is complete
  skipped,      // the package was already up to date (stale_reason() found nothing)
  failed,       // the conversion failed: `error` says why
  interrupted,  // the process running it ended before it finished (killed, cancelled, out of time)
};
std::string_view status_name(ItemStatus status);
std::optional<ItemStatus> status_from_name(std::string_view name);
// done and skipped: the package is there and up to date.
inline bool is_finished(ItemStatus s) { return s == ItemStatus::done || s == ItemStatus::skipped; }

struct BatchItem {
  std::size_t index = 0;
  std::filesystem::path input;   // absolute
  std::filesystem::path output;  // absolute
  nlohmann::json parameters;     // to_json(ConversionParameters)
  std::filesystem::path log;     // absolute
  ItemStatus status = ItemStatus::pending;
  double seconds = 0;                // wall time of the conversion (or of the up-to-date check)
  std::uint64_t peak_rss_bytes = 0;  // of the process that converted it
  std::string error;                 // failed, interrupted: the message; skipped: why nothing was done
  std::string job;                   // who ran it: "local" or the Slurm task "JOBID_TASK"
  std::string host;                  // where it ran
};

nlohmann::json to_json(const BatchItem& item);
// Throws vxp::Error (bad_input) naming `where` and the field.
BatchItem batch_item_from_json(const nlohmann::json& json, const std::string& where);

std::filesystem::path manifest_path(const std::filesystem::path& outdir);
std::filesystem::path result_path(const std::filesystem::path& outdir, std::size_t index);

// The items of a batch: for each input a mesh, OUTDIR/<stem>.vxp with `parameters`, in the order given.
// An input ending in .jsonl is a manifest of inputs instead: one object a line with "input" and optionally
// "output" and "parameters" (missing ones from the command line; relative paths against the manifest's
// folder). Inputs and outputs are made absolute (the tasks of a cluster run from other folders). Throws
// vxp::Error: usage when two items would write the same output (naming both inputs), bad_input for a
// manifest line that does not parse (naming the file and line).
std::vector<BatchItem> plan_batch(const std::vector<std::string>& inputs, const std::filesystem::path& outdir,
                                  const std::optional<ConversionParameters>& parameters);

// Reads OUTDIR/manifest.jsonl (or another file written by write_manifest). Throws vxp::Error (bad_input)
// naming the file and line.
std::vector<BatchItem> read_manifest(const std::filesystem::path& manifest);
// Writes the items atomically, one line each.
void write_manifest(const std::filesystem::path& manifest, const std::vector<BatchItem>& items);

// The result file of `item` (status and measures), atomically; read_result returns it if there is one
// that belongs to this very item (same input, output and parameters), else nullopt.
void write_result(const std::filesystem::path& outdir, const BatchItem& item);
std::optional<BatchItem> read_result(const std::filesystem::path& outdir, const BatchItem& item);
void remove_result(const std::filesystem::path& outdir, const BatchItem& item);

// Counts per status and the items: {"outdir", "manifest", "counts": {status: n}, "items": [...]}.
nlohmann::json batch_summary(const std::filesystem::path& outdir, const std::vector<BatchItem>& items);

// The item numbered `index`; throws vxp::Error (usage) naming the manifest if it has none.
const BatchItem& item_at(const std::vector<BatchItem>& items, std::size_t index, const std::filesystem::path& manifest);

}  // namespace vxp
