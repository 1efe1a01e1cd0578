#include "vxp/formats/proxy_mesh.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "vxp/formats/error.h"
#include "vxp/formats/package_reader.h"

namespace vxp {

namespace {
constexpr std::size_t kProxyHeaderSize = 16;
}

std::vector<std::byte> encode_proxy_mesh(const ProxyMesh& mesh) {
  const std::uint32_t counts[2] = {static_cast<std::uint32_t>(mesh.positions.size()),
                                   static_cast<std::uint32_t>(mesh.triangles.size())};
  std::vector<std::byte> out(kProxyHeaderSize + mesh.positions.size() * 12 + mesh.triangles.size() * 12);
  std::memcpy(out.data(), counts, sizeof counts);
  std::memcpy(out.data() + kProxyHeaderSize, mesh.positions.data(), mesh.positions.size() * 12);
  std::memcpy(out.data() + kProxyHeaderSize + mesh.positions.size() * 12, mesh.triangles.data(),
              mesh.triangles.size() * 12);
  return out;
}

ProxyMesh decode_proxy_mesh(std::span<const std::byte> raw, const std::string& where) {
  if (raw.size() < kProxyHeaderSize)
    throw Error(ErrorKind::bad_input, where + ": " + std::to_string(raw.size()) + " bytes, shorter than its header");
  std::uint32_t counts[2];
  std::uint64_t reserved = 0;
  std::memcpy(counts, raw.data(), sizeof counts);
  std::memcpy(&reserved, raw.data() + 8, sizeof reserved);
  if (reserved != 0) throw Error(ErrorKind::bad_input, where + ": reserved header field is not 0");
  const std::uint64_t expected = kProxyHeaderSize + std::uint64_t(counts[0]) * 12 + std::uint64_t(counts[1]) * 12;
  if (raw.size() != expected)
    throw Error(ErrorKind::bad_input, where + ": " + std::to_string(counts[0]) + " vertices and " +
                                          std::to_string(counts[1]) + " triangles need " + std::to_string(expected) +
                                          " bytes, the section has " + std::to_string(raw.size()));
  ProxyMesh mesh;
  mesh.positions.resize(counts[0]);
  mesh.triangles.resize(counts[1]);
  std::memcpy(mesh.positions.data(), raw.data() + kProxyHeaderSize, mesh.positions.size() * 12);
  std::memcpy(mesh.triangles.data(), raw.data() + kProxyHeaderSize + mesh.positions.size() * 12,
              mesh.triangles.size() * 12);
  for (std::size_t i = 0; i < mesh.positions.size(); ++i)
    for (float c : mesh.positions[i])
      if (!std::isfinite(c))
        throw Error(ErrorKind::bad_input, where + ": vertex " + std::to_string(i) + " is not finite");
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i)
    for (std::uint32_t v : mesh.triangles[i])
      if (v >= counts[0])
        throw Error(ErrorKind::bad_input, where + ": triangle " + std::to_string(i) + " names vertex " +
                                              std::to_string(v) + " of " + std::to_string(counts[0]));
  return mesh;
}

const SectionInfo* proxy_section_for_level(const PackageReader& reader, std::uint32_t level) {
  for (std::uint32_t l = std::min(level, pkg::kMaxLevel) + 1; l-- > 0;)
    if (const SectionInfo* section = reader.find(pkg::SectionKind::level_proxy_mesh, l)) return section;
  return reader.find(pkg::SectionKind::proxy_mesh, pkg::kNoLevel);
}

ProxyMesh read_proxy_for_level(const PackageReader& reader, std::uint32_t level) {
  const SectionInfo* section = proxy_section_for_level(reader, level);
  if (!section)
    throw_bad_input(reader.path(), "level_proxy_mesh",
                    "no proxy serves level " + std::to_string(level) + " (run `vxp simplify-proxy` on the package)");
  ProxyMesh mesh = decode_proxy_mesh(reader.read(*section), reader.where(*section));
  if (mesh.triangles.size() != section->item_count)
    throw Error(ErrorKind::bad_input, reader.where(*section) + ": " + std::to_string(mesh.triangles.size()) +
                                          " triangles, the TOC says " + std::to_string(section->item_count));
  return mesh;
}

}  // namespace vxp
