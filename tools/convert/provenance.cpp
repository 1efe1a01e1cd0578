#include "tools/convert/provenance.h"

#include <fcntl.h>
#include <unistd.h>
#include <xxhash.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <vector>

#include "vxp/formats/error.h"
#include "vxp/formats/metadata.h"
#include "vxp/formats/package_reader.h"
#include "vxp/version.h"

namespace vxp {

nlohmann::json to_json(const ConversionParameters& p) {
  return {{"level", p.level},
          {"texture", p.texture},
          {"codec", pkg::codec_name(p.points_codec)},
          {"page_size", p.lookup.page_size},
          {"block_size", p.lookup.block_size},
          {"lookup_codec", pkg::codec_name(p.lookup.codec)},
          {"proxy_level", p.proxy.proxy_level},
          {"proxy_triangles", p.proxy.target_triangles},
          {"proxy_margin", p.proxy.margin},
          {"proxy_adaptivity", p.proxy.mesh_adaptivity}};
}

ConversionParameters conversion_parameters_from_json(const nlohmann::json& json, const std::string& where) {
  if (!json.is_object()) throw_bad_input(where, "parameters", "expected a JSON object");
  ConversionParameters p;
  auto unsigned_field = [&](const char* name, std::uint32_t& value, bool required) {
    const auto it = json.find(name);
    if (it == json.end()) {
      if (required) throw_bad_input(where, "parameters", std::string("missing \"") + name + "\"");
      return;
    }
    if (!it->is_number_unsigned())
      throw_bad_input(where, std::string("parameters.") + name, "expected a non-negative integer");
    value = it->get<std::uint32_t>();
  };
  auto codec_field = [&](const char* name, pkg::Codec& value) {
    const auto it = json.find(name);
    if (it == json.end()) return;
    const auto codec = it->is_string() ? pkg::codec_from_name(it->get<std::string>()) : std::nullopt;
    if (!codec) throw_bad_input(where, std::string("parameters.") + name, "expected \"none\" or \"zstd\"");
    value = *codec;
  };
  unsigned_field("level", p.level, true);
  if (p.level < 1 || p.level > 16) throw_bad_input(where, "parameters.level", "expected 1 .. 16");
  if (const auto it = json.find("texture"); it != json.end()) {
    if (!it->is_string()) throw_bad_input(where, "parameters.texture", "expected a string");
    p.texture = it->get<std::string>();
  }
  codec_field("codec", p.points_codec);
  codec_field("lookup_codec", p.lookup.codec);
  if (const auto it = json.find("page_size"); it != json.end()) {
    if (it->is_number_unsigned()) {
      p.lookup.page_size.fill(it->get<std::uint32_t>());
    } else if (it->is_array() && it->size() == 3 &&
               std::all_of(it->begin(), it->end(), [](const auto& v) { return v.is_number_unsigned(); })) {
      p.lookup.page_size = it->get<std::array<std::uint32_t, 3>>();
    } else {
      throw_bad_input(where, "parameters.page_size", "expected N or [x, y, z]");
    }
  }
  unsigned_field("block_size", p.lookup.block_size, false);
  unsigned_field("proxy_level", p.proxy.proxy_level, false);
  unsigned_field("proxy_triangles", p.proxy.target_triangles, false);
  unsigned_field("proxy_margin", p.proxy.margin, false);
  if (const auto it = json.find("proxy_adaptivity"); it != json.end()) {
    if (!it->is_number() || it->get<double>() < 0 || it->get<double>() > 1)
      throw_bad_input(where, "parameters.proxy_adaptivity", "expected a number in [0, 1]");
    p.proxy.mesh_adaptivity = it->get<double>();
  }
  return p;
}

nlohmann::json file_fingerprint(const std::filesystem::path& file) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw_environment(file, std::string("cannot open: ") + std::strerror(errno));
  XXH3_state_t* state = XXH3_createState();
  XXH3_128bits_reset(state);
  std::vector<char> buffer(1 << 20);
  std::uint64_t size = 0;
  for (;;) {
    const ssize_t n = ::read(fd, buffer.data(), buffer.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int err = errno;
      XXH3_freeState(state);
      ::close(fd);
      throw_environment(file, std::string("cannot read: ") + std::strerror(err));
    }
    if (n == 0) break;
    XXH3_128bits_update(state, buffer.data(), static_cast<std::size_t>(n));
    size += static_cast<std::uint64_t>(n);
  }
  const XXH128_hash_t hash = XXH3_128bits_digest(state);
  XXH3_freeState(state);
  ::close(fd);
  char hex[33];
  std::snprintf(hex, sizeof hex, "%016llx%016llx", static_cast<unsigned long long>(hash.high64),
                static_cast<unsigned long long>(hash.low64));
  return {{"size", size}, {"xxh3_128", hex}};
}

namespace {

nlohmann::json texture_fingerprint(const ConversionParameters& parameters) {
  return parameters.texture.empty() ? nlohmann::json() : file_fingerprint(parameters.texture);
}

}  // namespace

nlohmann::json provenance_record(const std::filesystem::path& input, const ConversionParameters& parameters) {
  return {{"version", VXP_VERSION_STRING},
          {"parameters", to_json(parameters)},
          {"source", file_fingerprint(input)},
          {"texture", texture_fingerprint(parameters)}};
}

std::optional<std::string> stale_reason(const std::filesystem::path& input, const std::filesystem::path& output,
                                        const ConversionParameters& parameters) {
  std::error_code ec;
  if (!std::filesystem::exists(output, ec)) return "no package yet";
  Metadata metadata;
  try {
    const PackageReader reader(output);
    metadata = read_metadata(reader);
  } catch (const Error& e) {
    return std::string("the package does not read back (") + e.what() + ")";
  }
  const auto record = metadata.stages.find("convert");
  if (record == metadata.stages.end() || !record->is_object()) return "the package has no convert record";
  if (record->value("version", "") != VXP_VERSION_STRING)
    return "the package was made by vxp " + record->value("version", "?") + ", this is " + VXP_VERSION_STRING;
  if (metadata.source_file != input.string()) return "the package was made from " + metadata.source_file;
  if (record->value("parameters", nlohmann::json()) != to_json(parameters))
    return "the package was made with other parameters";
  const nlohmann::json source = record->value("source", nlohmann::json());
  std::uintmax_t size = std::filesystem::file_size(input, ec);
  if (ec) return "the input cannot be read (" + ec.message() + ")";
  // A size that differs settles it without reading the input.
  if (!source.is_object() || source.value("size", std::uintmax_t(0)) != size || source != file_fingerprint(input))
    return "the input changed since the package was made";
  if (record->value("texture", nlohmann::json()) != texture_fingerprint(parameters))
    return "the texture changed since the package was made";
  return std::nullopt;
}

}  // namespace vxp
