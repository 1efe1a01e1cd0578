#include "local_batch.h"

#include <chrono>
#include <map>

#include <signal.h>

#include "batch_task.h"
#include "process.h"
#include "tools/common/interrupt.h"

namespace vxp {

namespace {

// Ctrl-C or SIGTERM: the running conversions get SIGINT (a terminal's Ctrl-C reaches them anyway; a signal sent
// to the batch alone does not), end without leaving a package behind, and are recorded as interrupted; the
// items not started stay pending, so a rerun finishes the batch.
void stop_running(const std::filesystem::path& outdir, const std::filesystem::path& manifest,
                  std::vector<BatchItem>& items, std::map<pid_t, std::size_t>& running) {
  for (const auto& [pid, index] : running) ::kill(pid, SIGINT);
  while (!running.empty()) {
    const Finished end = wait_for_any_program();
    const auto it = running.find(end.pid);
    if (it == running.end()) continue;
    BatchItem& item = items[it->second];
    running.erase(it);
    item.status = ItemStatus::interrupted;
    item.error = item.input.string() + ": interrupted";
    item.peak_rss_bytes = end.peak_rss_bytes;
    write_result(outdir, item);
  }
  write_manifest(manifest, items);
}

}  // namespace

std::vector<BatchItem> run_local_batch(const std::filesystem::path& outdir, std::vector<BatchItem> items,
                                       const LocalBatchOptions& options) {
  std::filesystem::create_directories(outdir);
  const std::filesystem::path manifest = manifest_path(outdir);
  const std::filesystem::path vxp = options.vxp.empty() ? this_executable() : options.vxp;
  std::size_t finished = 0;
  auto record = [&](const BatchItem& item) {
    ++finished;
    if (options.on_result) options.on_result(item, finished, items.size());
  };

  std::vector<std::size_t> to_run;
  for (BatchItem& item : items) {
    remove_result(outdir, item);
    item.status = ItemStatus::pending;
    item.error.clear();
    item.job.clear();
    item.host.clear();
  }
  write_manifest(manifest, items);
  for (BatchItem& item : items) {
    throw_if_interrupted();
    if (!options.force) {
      const auto start = std::chrono::steady_clock::now();
      std::optional<std::string> stale;
      try {
        stale = stale_reason(item.input, item.output, conversion_parameters_from_json(item.parameters, ""));
      } catch (const std::exception& e) {
        stale = e.what();  // the item's own process reports it
      }
      if (!stale) {
        item.status = ItemStatus::skipped;
        item.error = "up to date";
        item.job = "local";
        item.host = host_name();
        item.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        write_result(outdir, item);
        record(item);
        continue;
      }
    }
    to_run.push_back(item.index);
  }
  write_manifest(manifest, items);

  std::map<pid_t, std::size_t> running;  // pid -> item index
  std::size_t next = 0;
  const unsigned jobs = std::max(1u, options.jobs);
  while (next < to_run.size() || !running.empty()) {
    while (next < to_run.size() && running.size() < jobs) {
      BatchItem& item = items[to_run[next++]];
      std::vector<std::string> argv = {
          vxp.string(), "convert", "--manifest", manifest.string(), "--item", std::to_string(item.index), "--force"};
      argv.insert(argv.end(), options.item_arguments.begin(), options.item_arguments.end());
      running[start_program(argv)] = item.index;
      item.status = ItemStatus::running;
      item.job = "local";
    }
    write_manifest(manifest, items);
    if (interrupt_requested()) {
      stop_running(outdir, manifest, items, running);
      throw Interrupted();
    }
    const Finished end = wait_for_any_program(/*return_when_interrupted=*/true);
    if (end.pid < 0) continue;  // interrupted: stopped at the top of the loop
    const auto it = running.find(end.pid);
    if (it == running.end()) continue;  // not one of ours
    BatchItem& item = items[it->second];
    running.erase(it);
    const std::optional<BatchItem> result = read_result(outdir, item);
    if (result && (is_finished(result->status) || result->status == ItemStatus::failed)) {
      item = *result;
      if (item.peak_rss_bytes == 0) item.peak_rss_bytes = end.peak_rss_bytes;
    } else {
      // The process ended without a result: it crashed or was killed. Its log has what it printed.
      item.status = ItemStatus::failed;
      item.error = item.input.string() + ": the conversion process " + describe_exit(end.exit_code) +
                   " (log: " + item.log.string() + ")";
      item.peak_rss_bytes = end.peak_rss_bytes;
      if (result) item.seconds = result->seconds;
      write_result(outdir, item);
    }
    record(item);
  }
  write_manifest(manifest, items);
  return items;
}

}  // namespace vxp
