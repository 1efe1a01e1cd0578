// vxp batch: the batch on a Slurm cluster. `submit` writes the manifest into OUTDIR (a folder every node
// sees) and submits one `sbatch --array` job; `status` folds the tasks' results and Slurm's view into the
// manifest and summarizes it; `resume` submits again what is unfinished or failed.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "batch_cli.h"
#include "command.h"
#include "tools/batch/batch_task.h"
#include "tools/batch/slurm.h"
#include "vxp/formats/error.h"

namespace vxp::cli {

namespace {

struct SlurmCli {
  SlurmOptions slurm;
  // For resume: copies each option given on the command line over the stored submission's options.
  std::vector<std::function<void(SlurmOptions&)>> apply;
};

void add_slurm_options(CLI::App& sub, SlurmCli& cli) {
  auto add = [&](const char* name, auto SlurmOptions::*member, const char* help) {
    CLI::Option* option = sub.add_option(name, cli.slurm.*member, help)->group("Slurm")->expected(1);
    cli.apply.push_back([option, member, &cli](SlurmOptions& into) {
      if (option->count() > 0) into.*member = cli.slurm.*member;
    });
  };
  add("--partition", &SlurmOptions::partition, "sbatch --partition");
  add("--account", &SlurmOptions::account, "sbatch --account");
  add("--time", &SlurmOptions::time, "sbatch --time: the limit of one array task (e.g. 2:00:00)");
  add("--mem", &SlurmOptions::mem, "sbatch --mem: memory of one array task (e.g. 16G)");
  add("--chunk", &SlurmOptions::chunk, "Inputs per array task");
  add("--cpus-per-task", &SlurmOptions::cpus_per_task, "sbatch --cpus-per-task, and the conversions' --threads");
  add("--max-running", &SlurmOptions::max_running, "At most this many tasks at once (the array's %N)");
  add("--job-name", &SlurmOptions::job_name, "sbatch --job-name");
  add("--vxp", &SlurmOptions::vxp, "The vxp binary the tasks run, as the nodes see it (default: this one)");
  add("--sbatch-arg", &SlurmOptions::sbatch_arguments,
      "Another #SBATCH line for the script, as --sbatch-arg=--qos=short (repeatable)");
}

std::filesystem::path absolute_folder(const std::string& folder) {
  return std::filesystem::absolute(folder).lexically_normal();
}

void print_submission(const SlurmSubmission& s, std::size_t inputs, const std::filesystem::path& outdir,
                      const GlobalOptions& global) {
  if (global.json || global.quiet) return;
  if (s.tasks.empty()) {
    std::fprintf(stderr, "batch: nothing to submit\n");
    return;
  }
  std::fprintf(stderr, "batch: submitted job %s: %zu array tasks for %zu inputs (%s)\n", s.job_id.c_str(),
               s.tasks.size(), inputs, s.script.c_str());
  std::fprintf(stderr, "batch: follow it with: vxp batch status %s\n", outdir.c_str());
}

nlohmann::json submission_json(const SlurmSubmission& s) {
  return {{"job_id", s.job_id}, {"script", s.script.string()}, {"tasks", s.tasks}};
}

void print_problems(const std::string& problems, const GlobalOptions& global) {
  if (!problems.empty() && !global.quiet)
    std::fprintf(stderr, "vxp: warning: %s(statuses from the result files alone)\n", problems.c_str());
}

}  // namespace

void add_batch_command(CLI::App& app, const GlobalOptions& global) {
  CLI::App* batch = app.add_subcommand("batch", "Batch conversion on a Slurm cluster: submit, status, resume");
  batch->require_subcommand(1);

  // submit
  struct Submit {
    std::vector<std::string> inputs;
    std::string outdir;
    bool slurm = false, force = false;
    ConversionCliOptions conversion;
    SlurmCli cli;
  };
  auto s = std::make_shared<Submit>();
  CLI::App* submit = batch->add_subcommand(
      "submit", "Write OUTDIR/manifest.jsonl for the inputs and submit one sbatch --array job that converts them");
  submit->add_option("inputs", s->inputs, "Meshes, or .jsonl manifests of inputs")->required();
  submit->add_option("-o,--output", s->outdir, "The batch folder, on a file system every node sees")->required();
  submit->add_flag("--slurm", s->slurm, "Run on Slurm (sbatch --array): the only back end so far")->required();
  submit->add_flag("--force", s->force, "Convert even the inputs whose package is up to date");
  add_conversion_options(*submit, s->conversion);
  add_slurm_options(*submit, s->cli);
  submit->callback([s, &global] {
    const std::filesystem::path outdir = absolute_folder(s->outdir);
    const std::filesystem::path manifest = manifest_path(outdir);
    std::error_code ec;
    if (std::filesystem::exists(manifest, ec)) {
      std::vector<BatchItem> previous = read_manifest(manifest);
      refresh_slurm_status(outdir, previous);
      for (const BatchItem& item : previous)
        if (item.status == ItemStatus::queued || item.status == ItemStatus::running)
          throw Error(ErrorKind::usage, outdir.string() + " has a batch in progress (" + item.input.string() + " is " +
                                            std::string(status_name(item.status)) +
                                            "): wait for it, scancel it, or use another folder");
    }
    std::vector<BatchItem> items = plan_batch(s->inputs, outdir, conversion_parameters(s->conversion));
    std::filesystem::create_directories(outdir);
    std::vector<std::size_t> which;
    for (BatchItem& item : items) {
      remove_result(outdir, item);
      const auto stale =
          s->force ? std::optional<std::string>("--force")
                   : stale_reason(item.input, item.output, conversion_parameters_from_json(item.parameters, ""));
      if (stale) {
        which.push_back(item.index);
        continue;
      }
      item.status = ItemStatus::skipped;
      item.error = "up to date";
      item.job = "local";
      item.host = host_name();
      write_result(outdir, item);
    }
    write_manifest(manifest, items);
    SlurmOptions options = s->cli.slurm;
    options.force = s->force;
    const SlurmSubmission submission = submit_slurm_array(outdir, items, which, options);
    print_submission(submission, which.size(), outdir, global);
    if (global.json) {
      nlohmann::json summary = batch_summary(outdir, items);
      summary["submission"] = submission_json(submission);
      std::cout << summary.dump(2) << "\n";
    }
  });

  // status
  auto status_dir = std::make_shared<std::string>();
  CLI::App* status = batch->add_subcommand(
      "status",
      "Fold the results and Slurm's view into OUTDIR/manifest.jsonl and summarize: done, failed with "
      "reasons, queued, running, interrupted");
  status->add_option("outdir", *status_dir, "The batch folder")->required();
  status->callback([status_dir, &global] {
    const std::filesystem::path outdir = absolute_folder(*status_dir);
    std::vector<BatchItem> items = read_manifest(manifest_path(outdir));
    const std::string problems = refresh_slurm_status(outdir, items);
    print_problems(problems, global);
    print_batch_summary(outdir, items,
                        problems.empty() ? nlohmann::json::object() : nlohmann::json{{"slurm_problems", problems}},
                        global);
  });

  // resume
  struct Resume {
    std::string outdir;
    bool only_unfinished = false;
    SlurmCli cli;
  };
  auto r = std::make_shared<Resume>();
  CLI::App* resume = batch->add_subcommand(
      "resume",
      "Submit again, as a new array job, the items that are unfinished (never run, interrupted) or "
      "failed, with the options of the last submission (those given here replace them)");
  resume->add_option("outdir", r->outdir, "The batch folder")->required();
  resume->add_flag("--only-unfinished", r->only_unfinished, "Leave the failed items alone");
  add_slurm_options(*resume, r->cli);
  resume->callback([r, &global] {
    const std::filesystem::path outdir = absolute_folder(r->outdir);
    std::vector<BatchItem> items = read_manifest(manifest_path(outdir));
    const std::string problems = refresh_slurm_status(outdir, items);
    if (!problems.empty()) throw Error(ErrorKind::environment, "cannot tell what is still running: " + problems);
    SlurmOptions options;
    std::ifstream stored(slurm_options_path(outdir));
    if (stored) {
      std::stringstream text;
      text << stored.rdbuf();
      options = slurm_options_from_json(nlohmann::json::parse(text.str(), nullptr, false));
    }
    for (const auto& apply : r->cli.apply) apply(options);
    const std::vector<std::size_t> which = unfinished_items(items, !r->only_unfinished);
    const SlurmSubmission submission = submit_slurm_array(outdir, items, which, options);
    print_submission(submission, which.size(), outdir, global);
    if (global.json) {
      nlohmann::json summary = batch_summary(outdir, items);
      summary["submission"] = submission_json(submission);
      std::cout << summary.dump(2) << "\n";
    }
  });
}

}  // namespace vxp::cli
