#include "batch_task.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>

#include "tools/common/interrupt.h"
#include "tools/convert/convert.h"
#include "tools/voxelize/voxelize.h"
#include "vxp/formats/error.h"

namespace vxp {

std::string host_name() {
  char name[256] = {};
  if (::gethostname(name, sizeof name - 1) != 0) return "?";
  return name;
}

namespace {

// PackageWriter's temporaries are ".NAME.tmp-XXXXXX" beside the target. Only one process runs an item at
// a time (a batch never hands the same item to two tasks), so any such file is a leftover of a killed run.
void remove_leftover_temporaries(const std::filesystem::path& output) {
  const std::string prefix = "." + output.filename().string() + ".tmp-";
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(output.parent_path(), ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() == prefix.size() + 6 && name.compare(0, prefix.size(), prefix) == 0) {
      std::fprintf(stderr, "removing %s, left by a run that was killed\n", entry.path().c_str());
      std::filesystem::remove(entry.path(), ec);
    }
  }
}

}  // namespace

BatchItem run_batch_item(const std::filesystem::path& outdir, BatchItem item, const BatchTaskOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  item.job = options.job;
  item.host = host_name();
  item.error.clear();
  item.status = ItemStatus::running;
  item.seconds = 0;
  item.peak_rss_bytes = 0;
  try {
    write_result(outdir, item);
    std::filesystem::create_directories(item.output.parent_path());
    remove_leftover_temporaries(item.output);
    const ConversionParameters parameters = conversion_parameters_from_json(item.parameters, item.input.string());
    const std::optional<std::string> stale =
        options.force ? std::optional<std::string>("--force") : stale_reason(item.input, item.output, parameters);
    if (!stale) {
      item.status = ItemStatus::skipped;
      item.error = "up to date";
      std::fprintf(stderr, "skipped %s: %s is up to date\n", item.input.c_str(), item.output.c_str());
    } else {
      if (options.force)  // the batch that started this process has checked the package
        std::fprintf(stderr, "converting %s to %s\n", item.input.c_str(), item.output.c_str());
      else
        std::fprintf(stderr, "converting %s to %s (%s)\n", item.input.c_str(), item.output.c_str(), stale->c_str());
      ConversionHooks hooks;
      hooks.show_progress = options.show_progress;
      hooks.warning = [](const std::string& w) { std::fprintf(stderr, "warning: %s\n", w.c_str()); };
      const nlohmann::json report = convert_mesh(item.input, item.output, parameters, hooks);
      for (const auto& s : report["stages"])
        std::fprintf(stderr, "  %-20s %8.2f CPU s\n", s["stage"].get<std::string>().c_str(),
                     s["cpu_seconds"].get<double>());
      for (const auto& p : report["phases"])
        std::fprintf(stderr, "  %-20s %8.2f s   peak RSS %7.0f MiB\n", p["phase"].get<std::string>().c_str(),
                     p["seconds"].get<double>(), p["peak_rss_bytes_after"].get<double>() / 1048576.0);
      std::fprintf(stderr, "done: %llu voxels, %llu bytes\n",
                   static_cast<unsigned long long>(report["voxels"].get<std::uint64_t>()),
                   static_cast<unsigned long long>(report["package_bytes"].get<std::uint64_t>()));
      item.status = ItemStatus::done;
    }
  } catch (const Interrupted&) {
    // Recorded, then passed on: the process ends by the signal, its package's temporary file already removed.
    // Interrupted, not failed: `vxp batch resume` redoes it (the input is not at fault).
    item.status = ItemStatus::interrupted;
    item.error = item.input.string() + ": interrupted";
    item.seconds = elapsed();
    item.peak_rss_bytes = peak_rss_bytes();
    std::fprintf(stderr, "interrupted\n");
    try {
      write_result(outdir, item);
    } catch (const std::exception&) {
    }
    throw;
  } catch (const std::bad_alloc&) {
    item.status = ItemStatus::failed;
    item.error = item.input.string() + ": out of memory";
  } catch (const std::exception& e) {
    item.status = ItemStatus::failed;
    item.error = e.what();
  }
  if (item.status == ItemStatus::failed) std::fprintf(stderr, "failed: %s\n", item.error.c_str());
  item.seconds = elapsed();
  item.peak_rss_bytes = peak_rss_bytes();
  try {
    write_result(outdir, item);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vxp: error: cannot record the result: %s\n", e.what());
    if (item.status != ItemStatus::failed) {
      item.status = ItemStatus::failed;
      item.error = e.what();
    }
  }
  return item;
}

void redirect_stderr_to_log(const BatchItem& item, const std::string& job) {
  std::error_code ec;
  std::filesystem::create_directories(item.log.parent_path(), ec);
  const int fd = ::open(item.log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0666);
  if (fd < 0) throw_environment(item.log, std::string("cannot open the log: ") + std::strerror(errno));
  std::fflush(stderr);
  ::dup2(fd, 2);
  ::close(fd);
  const std::time_t now = std::time(nullptr);
  char when[64];
  std::strftime(when, sizeof when, "%Y-%m-%d %H:%M:%S %z", std::localtime(&now));
  std::fprintf(stderr, "== item %zu, job %s, host %s, pid %d, %s\n", item.index, job.c_str(), host_name().c_str(),
               static_cast<int>(::getpid()), when);
}

}  // namespace vxp
