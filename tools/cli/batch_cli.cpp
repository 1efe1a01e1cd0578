#include "batch_cli.h"

#include <cstdio>
#include <iostream>

#include "stage_options.h"
#include "vxp/formats/error.h"

namespace vxp::cli {

void add_conversion_options(CLI::App& sub, ConversionCliOptions& o) {
  sub.add_option("--level", o.level, "Finest level L: 2^L voxels along the longest side")->check(CLI::Range(1, 16));
  sub.add_option("--texture", o.texture, "Base-colour texture for a mesh whose file names none");
  sub.add_option("--codec", o.codec, "Codec of the point sections")->check(CLI::IsMember({"none", "zstd"}));
  add_page_size_options(sub, o.page_size, o.block_size);
  add_proxy_options(sub, o.proxy);
}

std::optional<ConversionParameters> conversion_parameters(const ConversionCliOptions& o) {
  const LookupOptions lookup = lookup_options(o.page_size, o.block_size);  // refuse a bad page size first
  if (o.level == 0) return std::nullopt;
  ConversionParameters p;
  p.level = o.level;
  p.texture = o.texture;
  p.points_codec = *pkg::codec_from_name(o.codec);
  p.lookup = lookup;
  p.proxy = o.proxy;
  return p;
}

void print_item_line(const BatchItem& item, std::size_t finished, std::size_t total) {
  std::string line = "[" + std::to_string(finished) + "/" + std::to_string(total) + "] ";
  char text[256];
  std::snprintf(text, sizeof text, "%-8s %-24s %7.2f s %6.0f MiB", std::string(status_name(item.status)).c_str(),
                item.input.filename().c_str(), item.seconds, double(item.peak_rss_bytes) / 1048576.0);
  line += text;
  if (item.status == ItemStatus::failed) line += "  " + item.error;
  std::fprintf(stderr, "%s\n", line.c_str());
}

void print_batch_summary(const std::filesystem::path& outdir, const std::vector<BatchItem>& items,
                         const nlohmann::json& extra, const GlobalOptions& global) {
  nlohmann::json summary = batch_summary(outdir, items);
  summary.update(extra);
  if (global.json) {
    std::cout << summary.dump(2) << "\n";
    return;
  }
  if (global.quiet) return;
  std::string counts;
  for (ItemStatus status : {ItemStatus::done, ItemStatus::skipped, ItemStatus::failed, ItemStatus::interrupted,
                            ItemStatus::running, ItemStatus::queued, ItemStatus::pending}) {
    const int n = summary["counts"][std::string(status_name(status))].get<int>();
    if (n > 0) counts += (counts.empty() ? "" : ", ") + std::to_string(n) + " " + std::string(status_name(status));
  }
  std::string timing;
  if (extra.contains("seconds")) {
    char text[64];
    std::snprintf(text, sizeof text, " in %.2f s", extra["seconds"].get<double>());
    timing = text;
    if (extra.contains("jobs")) timing += " (-j " + std::to_string(extra["jobs"].get<unsigned>()) + ")";
  }
  std::fprintf(stderr, "batch: %zu inputs: %s%s\n", items.size(), counts.empty() ? "none" : counts.c_str(),
               timing.c_str());
  for (const BatchItem& item : items) {
    // The counts say enough about items that wait or run; list those that need a look.
    if (item.status != ItemStatus::failed && item.status != ItemStatus::interrupted) continue;
    // Errors name their file already ("FILE: WHERE: WHAT").
    const bool named = item.error.rfind(item.input.string(), 0) == 0;
    std::fprintf(stderr, "  %-11s %s%s%s\n", std::string(status_name(item.status)).c_str(),
                 named ? "" : item.input.c_str(), named || item.error.empty() ? "" : ": ", item.error.c_str());
  }
  std::fprintf(stderr, "manifest: %s\n", manifest_path(outdir).c_str());
}

void fail_if_any_failed(const std::vector<BatchItem>& items) {
  std::size_t failed = 0;
  std::string names;
  for (const BatchItem& item : items)
    if (item.status == ItemStatus::failed) {
      names += (failed++ ? ", " : "") + item.input.string();
    }
  if (failed > 0)
    throw Error(ErrorKind::bad_input, std::to_string(failed) + " of " + std::to_string(items.size()) +
                                          " inputs failed: " + names + " (the manifest has each error)");
}

}  // namespace vxp::cli
