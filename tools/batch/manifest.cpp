#include "manifest.h"

#include <unistd.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "tools/common/atomic_output.h"
#include "vxp/formats/error.h"

namespace vxp {

namespace {

constexpr std::array<std::pair<ItemStatus, std::string_view>, 7> kStatusNames = {{
    {ItemStatus::pending, "pending"},
    {ItemStatus::queued, "queued"},
    {ItemStatus::running, "running"},
    {ItemStatus::done, "done"},
    {ItemStatus::skipped, "skipped"},
    {ItemStatus::failed, "failed"},
    {ItemStatus::interrupted, "interrupted"},
}};

std::filesystem::path absolute_path(const std::filesystem::path& path, const std::filesystem::path& base = {}) {
  if (path.is_absolute()) return path.lexically_normal();
  return ((base.empty() ? std::filesystem::current_path() : std::filesystem::absolute(base)) / path).lexically_normal();
}

std::filesystem::path log_path(const std::filesystem::path& outdir, std::size_t index,
                               const std::filesystem::path& output) {
  char number[32];
  std::snprintf(number, sizeof number, "%06zu-", index);
  return outdir / "logs" / (number + output.stem().string() + ".log");
}

std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw_bad_input(file, "", "cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void write_text(const std::filesystem::path& file, const std::string& text) {
  std::filesystem::create_directories(file.parent_path());
  write_atomically(file, [&](const std::filesystem::path& temporary) {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out << text;
    out.close();
    if (!out) throw_environment(temporary, "cannot write");
  });
}

}  // namespace

std::string_view status_name(ItemStatus status) {
  for (const auto& [s, name] : kStatusNames)
    if (s == status) return name;
  return "?";
}

std::optional<ItemStatus> status_from_name(std::string_view name) {
  for (const auto& [s, n] : kStatusNames)
    if (n == name) return s;
  return std::nullopt;
}

nlohmann::json to_json(const BatchItem& item) {
  nlohmann::json j = {
      {"index", item.index},           {"input", item.input.string()}, {"output", item.output.string()},
      {"parameters", item.parameters}, {"log", item.log.string()},     {"status", status_name(item.status)}};
  if (item.status != ItemStatus::pending && item.status != ItemStatus::queued) {
    j["seconds"] = item.seconds;
    j["peak_rss_bytes"] = item.peak_rss_bytes;
  }
  if (!item.error.empty()) j["error"] = item.error;
  if (!item.job.empty()) j["job"] = item.job;
  if (!item.host.empty()) j["host"] = item.host;
  return j;
}

BatchItem batch_item_from_json(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw_bad_input(where, "", "expected a JSON object");
  auto string_field = [&](const char* name, bool required) -> std::string {
    const auto it = j.find(name);
    if (it == j.end()) {
      if (required) throw_bad_input(where, "", std::string("missing \"") + name + "\"");
      return {};
    }
    if (!it->is_string()) throw_bad_input(where, name, "expected a string");
    return it->get<std::string>();
  };
  BatchItem item;
  if (!j.contains("index") || !j["index"].is_number_unsigned())
    throw_bad_input(where, "index", "expected a non-negative integer");
  item.index = j["index"].get<std::size_t>();
  item.input = string_field("input", true);
  item.output = string_field("output", true);
  item.log = string_field("log", false);
  item.parameters = j.value("parameters", nlohmann::json());
  conversion_parameters_from_json(item.parameters, where);  // refuse bad parameters here, not in a task
  const std::string status = string_field("status", false);
  if (!status.empty()) {
    const auto s = status_from_name(status);
    if (!s) throw_bad_input(where, "status", "unknown status '" + status + "'");
    item.status = *s;
  }
  if (const auto it = j.find("seconds"); it != j.end() && it->is_number()) item.seconds = it->get<double>();
  if (const auto it = j.find("peak_rss_bytes"); it != j.end() && it->is_number_unsigned())
    item.peak_rss_bytes = it->get<std::uint64_t>();
  item.error = string_field("error", false);
  item.job = string_field("job", false);
  item.host = string_field("host", false);
  return item;
}

std::filesystem::path manifest_path(const std::filesystem::path& outdir) { return outdir / "manifest.jsonl"; }

std::filesystem::path result_path(const std::filesystem::path& outdir, std::size_t index) {
  char name[32];
  std::snprintf(name, sizeof name, "%06zu.json", index);
  return outdir / "results" / name;
}

std::vector<BatchItem> plan_batch(const std::vector<std::string>& inputs, const std::filesystem::path& outdir_given,
                                  const std::optional<ConversionParameters>& parameters) {
  const std::filesystem::path outdir = absolute_path(outdir_given);
  std::vector<BatchItem> items;
  auto add = [&](const std::filesystem::path& input, const std::filesystem::path& output,
                 const nlohmann::json& item_parameters) {
    BatchItem item;
    item.index = items.size();
    item.input = input;
    item.output = output;
    item.parameters = item_parameters;
    // A texture is read by tasks in other folders too.
    if (!item.parameters.value("texture", "").empty())
      item.parameters["texture"] = absolute_path(item.parameters["texture"].get<std::string>()).string();
    item.log = log_path(outdir, item.index, output);
    items.push_back(std::move(item));
  };
  const nlohmann::json default_parameters = parameters ? to_json(*parameters) : nlohmann::json();
  for (const std::string& input : inputs) {
    const std::filesystem::path path = input;
    if (path.extension() != ".jsonl") {
      if (!parameters) throw Error(ErrorKind::usage, input + ": the conversion parameters are missing (--level)");
      add(absolute_path(path), outdir / (path.stem().string() + ".vxp"), default_parameters);
      continue;
    }
    // A manifest of inputs.
    const std::string text = read_text(path);
    std::istringstream lines(text);
    std::string line;
    for (int number = 1; std::getline(lines, line); ++number) {
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      const std::string where = input + ": line " + std::to_string(number);
      const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
      if (j.is_discarded() || !j.is_object()) throw_bad_input(where, "", "not a JSON object");
      if (!j.contains("input") || !j["input"].is_string()) throw_bad_input(where, "input", "expected a string");
      const std::filesystem::path mesh = absolute_path(j["input"].get<std::string>(), path.parent_path());
      std::filesystem::path output = outdir / (mesh.stem().string() + ".vxp");
      if (j.contains("output")) {
        if (!j["output"].is_string()) throw_bad_input(where, "output", "expected a string");
        output = absolute_path(j["output"].get<std::string>(), path.parent_path());
      }
      nlohmann::json item_parameters = default_parameters;
      if (j.contains("parameters")) {
        item_parameters = j["parameters"];
        if (parameters && item_parameters.is_object())  // command-line values fill what the line leaves out
          for (const auto& [key, value] : default_parameters.items())
            if (!item_parameters.contains(key)) item_parameters[key] = value;
      }
      if (item_parameters.is_null()) throw_bad_input(where, "parameters", "missing, and no --level given");
      item_parameters = to_json(conversion_parameters_from_json(item_parameters, where));
      add(mesh, output, item_parameters);
    }
  }
  std::map<std::filesystem::path, std::filesystem::path> outputs;
  for (const BatchItem& item : items) {
    const auto [it, fresh] = outputs.emplace(item.output, item.input);
    if (!fresh)
      throw Error(ErrorKind::usage, item.input.string() + " and " + it->second.string() + " would both write " +
                                        item.output.string() + " (rename one, or give outputs in a manifest)");
  }
  return items;
}

std::vector<BatchItem> read_manifest(const std::filesystem::path& manifest) {
  const std::string text = read_text(manifest);
  std::istringstream lines(text);
  std::string line;
  std::vector<BatchItem> items;
  for (int number = 1; std::getline(lines, line); ++number) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string where = manifest.string() + ": line " + std::to_string(number);
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_discarded()) throw_bad_input(where, "", "not JSON");
    items.push_back(batch_item_from_json(j, where));
    if (items.back().index != items.size() - 1)
      throw_bad_input(where, "index",
                      "expected " + std::to_string(items.size() - 1) + " (items are numbered in order)");
  }
  return items;
}

void write_manifest(const std::filesystem::path& manifest, const std::vector<BatchItem>& items) {
  std::string text;
  for (const BatchItem& item : items) {
    text += to_json(item).dump();
    text += '\n';
  }
  write_text(manifest, text);
}

void write_result(const std::filesystem::path& outdir, const BatchItem& item) {
  write_text(result_path(outdir, item.index), to_json(item).dump(2) + "\n");
}

std::optional<BatchItem> read_result(const std::filesystem::path& outdir, const BatchItem& item) {
  const std::filesystem::path file = result_path(outdir, item.index);
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) return std::nullopt;
  try {
    const nlohmann::json j = nlohmann::json::parse(read_text(file), nullptr, false);
    if (j.is_discarded()) return std::nullopt;
    BatchItem result = batch_item_from_json(j, file.string());
    if (result.input != item.input || result.output != item.output || result.parameters != item.parameters)
      return std::nullopt;  // left by an earlier batch in this folder
    return result;
  } catch (const Error&) {
    return std::nullopt;
  }
}

void remove_result(const std::filesystem::path& outdir, const BatchItem& item) {
  std::error_code ignored;
  std::filesystem::remove(result_path(outdir, item.index), ignored);
}

nlohmann::json batch_summary(const std::filesystem::path& outdir, const std::vector<BatchItem>& items) {
  nlohmann::json counts = nlohmann::json::object();
  for (const auto& [status, name] : kStatusNames) counts[std::string(name)] = 0;
  nlohmann::json list = nlohmann::json::array();
  for (const BatchItem& item : items) {
    counts[std::string(status_name(item.status))] = counts[std::string(status_name(item.status))].get<int>() + 1;
    list.push_back(to_json(item));
  }
  return {{"outdir", outdir.string()},
          {"manifest", manifest_path(outdir).string()},
          {"inputs", items.size()},
          {"counts", counts},
          {"items", list}};
}

const BatchItem& item_at(const std::vector<BatchItem>& items, std::size_t index,
                         const std::filesystem::path& manifest) {
  if (index >= items.size())
    throw Error(ErrorKind::usage, manifest.string() + ": no item " + std::to_string(index) + " (it has " +
                                      std::to_string(items.size()) + ")");
  return items[index];
}

}  // namespace vxp
