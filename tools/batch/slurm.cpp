#include "slurm.h"

#include <sys/stat.h>

#include <fstream>
#include <map>
#include <sstream>

#include "process.h"
#include "tools/common/atomic_output.h"
#include "vxp/formats/error.h"

namespace vxp {

namespace {

// 'text' for bash, with embedded single quotes closed, escaped and reopened.
std::string shell_quote(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  return s;
}

void write_file_atomically(const std::filesystem::path& file, const std::string& text, bool executable) {
  std::filesystem::create_directories(file.parent_path());
  write_atomically(file, [&](const std::filesystem::path& temporary) {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out << text;
    out.close();
    if (!out) throw_environment(temporary, "cannot write");
    if (executable) ::chmod(temporary.c_str(), 0755);
  });
}

std::size_t submission_count(const std::filesystem::path& outdir) {
  std::ifstream in(outdir / "slurm" / "submissions.jsonl");
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) ++n;
  return n;
}

std::string sbatch_script(const std::filesystem::path& outdir, const SlurmOptions& options,
                          const std::vector<std::vector<std::size_t>>& tasks) {
  std::ostringstream s;
  s << "#!/bin/bash\n";
  s << "#SBATCH --job-name=" << options.job_name << "\n";
  s << "#SBATCH --array=0-" << tasks.size() - 1;
  if (options.max_running > 0) s << "%" << options.max_running;
  s << "\n";
  s << "#SBATCH --output=" << (outdir / "slurm" / "task-%A_%a.log").string() << "\n";
  if (!options.partition.empty()) s << "#SBATCH --partition=" << options.partition << "\n";
  if (!options.account.empty()) s << "#SBATCH --account=" << options.account << "\n";
  if (!options.time.empty()) s << "#SBATCH --time=" << options.time << "\n";
  if (!options.mem.empty()) s << "#SBATCH --mem=" << options.mem << "\n";
  if (options.cpus_per_task > 0) s << "#SBATCH --cpus-per-task=" << options.cpus_per_task << "\n";
  for (const auto& a : options.sbatch_arguments) s << "#SBATCH " << a << "\n";
  s << "# Written by `vxp batch`. Each array task converts its items one after another with the command a\n"
       "# local batch runs for each item; results go to results/, each item's messages to logs/.\n"
       "set -u\n";
  s << "vxp=" << shell_quote(options.vxp.string()) << "\n";
  s << "manifest=" << shell_quote((outdir / "manifest.jsonl").string()) << "\n";
  s << "tasks=(\n";
  for (const auto& task : tasks) {
    s << "  \"";
    for (std::size_t i = 0; i < task.size(); ++i) s << (i ? " " : "") << task[i];
    s << "\"\n";
  }
  s << ")\n";
  s << "extra=(" << (options.force ? "--force" : "") << ")\n";
  if (options.cpus_per_task > 0) s << "extra+=(--threads \"${SLURM_CPUS_PER_TASK:-1}\")\n";
  s << "status=0\n"
       "for item in ${tasks[$SLURM_ARRAY_TASK_ID]}; do\n"
       "  \"$vxp\" convert --manifest \"$manifest\" --item \"$item\" \\\n"
       "    --job \"${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}\" \"${extra[@]}\" || status=$?\n"
       "done\n"
       "exit $status\n";
  return s.str();
}

// A job state in which the task has not ended yet (Slurm's JOB_STATE names).
bool is_live(const std::string& state) {
  for (const char* s : {"PENDING", "CONFIGURING", "RUNNING", "COMPLETING", "SUSPENDED", "REQUEUED", "REQUEUE_HOLD",
                        "REQUEUE_FED", "RESIZING", "SIGNALING", "STAGE_OUT", "STOPPED", "RESV_DEL_HOLD"})
    if (state == s) return true;
  return false;
}

}  // namespace

nlohmann::json to_json(const SlurmOptions& o) {
  return {{"partition", o.partition},
          {"account", o.account},
          {"time", o.time},
          {"mem", o.mem},
          {"chunk", o.chunk},
          {"cpus_per_task", o.cpus_per_task},
          {"max_running", o.max_running},
          {"job_name", o.job_name},
          {"vxp", o.vxp.string()},
          {"sbatch_arguments", o.sbatch_arguments},
          {"force", o.force}};
}

SlurmOptions slurm_options_from_json(const nlohmann::json& j) {
  SlurmOptions o;
  if (!j.is_object()) return o;
  o.partition = j.value("partition", "");
  o.account = j.value("account", "");
  o.time = j.value("time", "");
  o.mem = j.value("mem", "");
  o.chunk = j.value("chunk", std::size_t(1));
  o.cpus_per_task = j.value("cpus_per_task", 0u);
  o.max_running = j.value("max_running", std::size_t(0));
  o.job_name = j.value("job_name", "vxp-batch");
  o.vxp = j.value("vxp", "");
  o.sbatch_arguments = j.value("sbatch_arguments", std::vector<std::string>());
  o.force = j.value("force", false);
  return o;
}

std::filesystem::path slurm_options_path(const std::filesystem::path& outdir) {
  return outdir / "slurm" / "options.json";
}

SlurmSubmission submit_slurm_array(const std::filesystem::path& outdir, std::vector<BatchItem>& items,
                                   const std::vector<std::size_t>& which, const SlurmOptions& options) {
  SlurmSubmission submission;
  const std::size_t chunk = std::max<std::size_t>(1, options.chunk);
  for (std::size_t i = 0; i < which.size(); i += chunk)
    submission.tasks.emplace_back(which.begin() + i, which.begin() + std::min(which.size(), i + chunk));
  if (submission.tasks.empty()) return submission;

  SlurmOptions used = options;
  if (used.vxp.empty()) used.vxp = this_executable();
  const std::filesystem::path manifest = manifest_path(outdir);
  std::filesystem::create_directories(outdir / "slurm");
  std::filesystem::create_directories(outdir / "logs");
  std::filesystem::create_directories(outdir / "results");
  // The manifest must be complete before the first task reads it.
  for (std::size_t index : which) {
    BatchItem& item = items[index];
    remove_result(outdir, item);
    item.status = ItemStatus::queued;
    item.error.clear();
    item.host.clear();
    item.job.clear();
  }
  write_manifest(manifest, items);
  submission.script = outdir / "slurm" / ("submit-" + std::to_string(submission_count(outdir) + 1) + ".sh");
  write_file_atomically(submission.script, sbatch_script(outdir, used, submission.tasks), true);
  write_file_atomically(slurm_options_path(outdir), to_json(used).dump(2) + "\n", false);

  const ProgramResult sbatch = run_program({"sbatch", "--parsable", submission.script.string()});
  if (sbatch.exit_code != 0) {
    for (std::size_t index : which) items[index].status = ItemStatus::pending;
    write_manifest(manifest, items);
    throw_environment(submission.script, "sbatch " + describe_exit(sbatch.exit_code) + ": " + trim(sbatch.err));
  }
  // --parsable prints "JOBID" or "JOBID;CLUSTER".
  submission.job_id = trim(sbatch.out.substr(0, sbatch.out.find(';')));
  for (std::size_t t = 0; t < submission.tasks.size(); ++t)
    for (std::size_t index : submission.tasks[t]) items[index].job = submission.job_id + "_" + std::to_string(t);
  write_manifest(manifest, items);

  std::ofstream log(outdir / "slurm" / "submissions.jsonl", std::ios::app);
  log << nlohmann::json{{"job_id", submission.job_id},
                        {"script", submission.script.string()},
                        {"tasks", submission.tasks},
                        {"options", to_json(used)}}
             .dump()
      << "\n";
  return submission;
}

std::string refresh_slurm_status(const std::filesystem::path& outdir, std::vector<BatchItem>& items) {
  std::string problems;
  // Which array tasks Slurm still has, and in which state: "JOBID_TASK" -> PENDING, RUNNING, ...
  std::map<std::string, std::string> live;
  std::map<std::string, std::string> ended;  // the final state of tasks that are gone (squeue, else sacct)
  bool squeue_ok = true;
  bool any_slurm = false;
  for (const BatchItem& item : items)
    if (item.job != "local" && !item.job.empty()) any_slurm = true;
  if (any_slurm) {
    // -t all: tasks that ended a short while ago too (MinJobAge), whose final state names what happened.
    const ProgramResult squeue = run_program({"squeue", "--me", "-h", "-r", "-t", "all", "-o", "%i|%T"});
    if (squeue.exit_code != 0) {
      squeue_ok = false;
      problems += "squeue " + describe_exit(squeue.exit_code) + ": " + trim(squeue.err) + "\n";
    }
    std::istringstream lines(squeue.out);
    for (std::string line; std::getline(lines, line);) {
      const auto bar = line.find('|');
      if (bar == std::string::npos) continue;
      const std::string task = line.substr(0, bar), state = trim(line.substr(bar + 1));
      if (is_live(state))
        live[task] = state;
      else
        ended[task] = state;
    }
  }
  auto final_state = [&](const std::string& task) -> std::string {
    if (const auto it = ended.find(task); it != ended.end()) return it->second;
    const std::string job = task.substr(0, task.find('_'));
    const ProgramResult sacct = run_program({"sacct", "-n", "-P", "-X", "-j", job, "-o", "JobID,State"});
    if (sacct.exit_code == 0) {
      std::istringstream lines(sacct.out);
      for (std::string line; std::getline(lines, line);) {
        const auto bar = line.find('|');
        if (bar != std::string::npos) ended[line.substr(0, bar)] = trim(line.substr(bar + 1));
      }
    }
    ended.try_emplace(task, "");
    return ended[task];
  };

  for (BatchItem& item : items) {
    const std::optional<BatchItem> result = read_result(outdir, item);
    if (result && (is_finished(result->status) || result->status == ItemStatus::failed)) {
      item = *result;
      continue;
    }
    if (item.job.empty() || item.job == "local" || !squeue_ok) {
      if (result) item = *result;
      continue;
    }
    if (item.status != ItemStatus::queued && item.status != ItemStatus::running) continue;
    const auto it = live.find(item.job);
    if (it != live.end()) {
      const bool started = result && result->status == ItemStatus::running;
      if (started) item = *result;
      item.status = started ? ItemStatus::running : ItemStatus::queued;
      continue;
    }
    const std::string state = final_state(item.job);
    item.status = ItemStatus::interrupted;
    item.error = "its Slurm task " + item.job + " ended " +
                 (result ? std::string("during the conversion") : std::string("before the conversion began")) +
                 (state.empty() ? std::string() : " (" + state + ")");
    if (result) {
      item.host = result->host;
      item.seconds = result->seconds;
    }
  }
  write_manifest(manifest_path(outdir), items);
  return problems;
}

std::vector<std::size_t> unfinished_items(const std::vector<BatchItem>& items, bool failed) {
  std::vector<std::size_t> out;
  for (const BatchItem& item : items)
    if (item.status == ItemStatus::pending || item.status == ItemStatus::interrupted ||
        (failed && item.status == ItemStatus::failed))
      out.push_back(item.index);
  return out;
}

}  // namespace vxp
