// vxp convert: every offline stage in order, mesh to .vxp package; many meshes at once into a folder
// (-j N at a time); and one item of a batch manifest (what a local batch's processes and Slurm tasks run).
#include <tbb/global_control.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>

#include "batch_cli.h"
#include "command.h"
#include "tools/batch/batch_task.h"
#include "tools/batch/local_batch.h"
#include "tools/batch/manifest.h"
#include "tools/common/interrupt.h"
#include "tools/convert/convert.h"
#include "vxp/formats/error.h"

namespace vxp::cli {

namespace {

struct Options {
  std::vector<std::string> inputs;
  std::string output;
  ConversionCliOptions conversion;
  unsigned threads = 0, jobs = 1;
  bool force = false;
  // One item of a batch.
  std::string manifest, job = "local";
  std::size_t item = 0;
};

// The stages' CPU seconds and the wall-clock phases: the streamed stages overlap in time.
void print_stage_table(const nlohmann::json& result) {
  std::fprintf(stderr, "  %-20s %9s\n", "stage", "CPU s");
  for (const auto& s : result["stages"])
    std::fprintf(stderr, "  %-20s %9.2f\n", s["stage"].get<std::string>().c_str(), s["cpu_seconds"].get<double>());
  std::fprintf(stderr, "  %-20s %9s %16s\n", "phase", "wall s", "peak RSS after");
  for (const auto& p : result["phases"])
    std::fprintf(stderr, "  %-20s %9.2f %12.0f MiB\n", p["phase"].get<std::string>().c_str(),
                 p["seconds"].get<double>(), p["peak_rss_bytes_after"].get<double>() / 1048576.0);
}

// `vxp convert MESH -o PKG`: one conversion, its report on stdout (--json) or stderr.
void convert_one(const Options& o, const ConversionParameters& parameters, const GlobalOptions& global) {
  ConversionHooks hooks;
  hooks.show_progress = global.show_progress();
  if (!global.quiet && !global.json)
    hooks.warning = [](const std::string& w) { std::fprintf(stderr, "vxp: warning: %s\n", w.c_str()); };
  const nlohmann::json result = convert_mesh(o.inputs.front(), o.output, parameters, hooks);
  if (global.json) {
    std::cout << result.dump(2) << "\n";
  } else if (!global.quiet) {
    print_stage_table(result);
    std::fprintf(stderr,
                 "converted %s: %llu voxels at level %u, %.2f MiB (%.2f bytes per finest voxel) in %.2f s: %s\n",
                 o.inputs.front().c_str(), static_cast<unsigned long long>(result["voxels"].get<std::uint64_t>()),
                 parameters.level, result["package_bytes"].get<double>() / 1048576.0,
                 result["bytes_per_finest_voxel"].get<double>(), result["seconds"].get<double>(), o.output.c_str());
  }
}

// `vxp convert IN... -o OUTDIR/ -j N`.
void convert_batch(const Options& o, const std::optional<ConversionParameters>& parameters,
                   const GlobalOptions& global) {
  const auto start = std::chrono::steady_clock::now();
  const std::filesystem::path outdir = std::filesystem::absolute(o.output).lexically_normal();
  std::vector<BatchItem> items = plan_batch(o.inputs, outdir, parameters);
  LocalBatchOptions options;
  options.jobs = o.jobs;
  options.force = o.force;
  if (o.threads > 0) options.item_arguments = {"--threads", std::to_string(o.threads)};
  if (!global.quiet && !global.json) options.on_result = print_item_line;
  items = run_local_batch(outdir, std::move(items), options);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  print_batch_summary(outdir, items, {{"seconds", seconds}, {"jobs", o.jobs}}, global);
  fail_if_any_failed(items);
}

// `vxp convert --manifest OUTDIR/manifest.jsonl --item I`: one item, its messages in its log.
void convert_item(const Options& o, const GlobalOptions& global) {
  const std::filesystem::path manifest = std::filesystem::absolute(o.manifest).lexically_normal();
  const std::vector<BatchItem> items = read_manifest(manifest);
  const BatchItem& item = item_at(items, o.item, manifest);
  redirect_stderr_to_log(item, o.job);
  BatchTaskOptions options;
  options.force = o.force;
  options.job = o.job;
  const BatchItem result = run_batch_item(manifest.parent_path(), item, options);
  if (global.json) std::cout << to_json(result).dump(2) << "\n";
  if (result.status == ItemStatus::failed) throw Error(ErrorKind::bad_input, result.error);
}

bool names_a_folder(const std::string& output) {
  std::error_code ec;
  return !output.empty() && (output.back() == '/' || std::filesystem::is_directory(output, ec));
}

// The callback: one conversion, a batch, or one item of a batch; Ctrl-C is handled by the caller.
void run_convert(const Options& o, const GlobalOptions& global) {
  std::unique_ptr<tbb::global_control> threads;
  if (o.threads > 0)
    threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, o.threads);
  if (!o.manifest.empty()) {
    if (!o.inputs.empty() || !o.output.empty())
      throw Error(ErrorKind::usage, "--manifest runs one item of a batch: give no inputs and no -o");
    return convert_item(o, global);
  }
  if (o.inputs.empty()) throw Error(ErrorKind::usage, "convert: give at least one input (or --manifest)");
  if (o.output.empty()) throw Error(ErrorKind::usage, "convert: -o is required");
  const std::optional<ConversionParameters> parameters = conversion_parameters(o.conversion);
  const bool batch = o.inputs.size() > 1 || names_a_folder(o.output) ||
                     std::filesystem::path(o.inputs.front()).extension() == ".jsonl";
  if (batch) return convert_batch(o, parameters, global);
  if (!parameters) throw Error(ErrorKind::usage, "convert: --level is required");
  convert_one(o, *parameters, global);
}

}  // namespace

void add_convert_command(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "convert",
      "Mesh to .vxp package: voxelize, build-svo, extract-lod-points, bake-lookup, simplify-proxy. Several "
      "inputs, or -o DIR/: a batch into DIR (DIR/manifest.jsonl records each input's result; up-to-date "
      "packages are skipped; exit code 2 if any input failed)");
  sub->add_option("inputs", o->inputs, "Meshes (.obj .ply .stl .off .gltf .glb), or .jsonl manifests of inputs");
  sub->add_option("-o,--output", o->output, "The package to write (.vxp), or the folder of a batch (DIR/)");
  add_conversion_options(*sub, o->conversion);
  sub->add_option("--threads", o->threads, "Worker threads per conversion (default: all cores)")
      ->check(CLI::Range(1, 1024));
  sub->add_option("-j,--jobs", o->jobs, "Batch: conversions at a time, each in its own process")
      ->capture_default_str()
      ->check(CLI::Range(1, 1024));
  sub->add_flag("--force", o->force, "Batch: convert even the inputs whose package is up to date");
  CLI::Option* manifest =
      sub->add_option("--manifest", o->manifest, "Run one item of this batch manifest (with --item)")
          ->group("Batch task (what a batch's processes and Slurm tasks run)");
  sub->add_option("--item", o->item, "The item's index in the manifest")
      ->needs(manifest)
      ->group("Batch task (what a batch's processes and Slurm tasks run)");
  sub->add_option("--job", o->job, "Who runs the item, for the record (a Slurm task: JOBID_TASK)")
      ->needs(manifest)
      ->group("Batch task (what a batch's processes and Slurm tasks run)");

  sub->callback([o, &global] { run_interruptible([&] { run_convert(*o, global); }); });
}

}  // namespace vxp::cli
