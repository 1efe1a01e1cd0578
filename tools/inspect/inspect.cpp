#include "inspect.h"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <bit>
#include <cinttypes>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "tools/common/atomic_output.h"
#include "tools/common/level_bytes.h"
#include "vxp/formats/coarse_occupancy.h"
#include "vxp/formats/error.h"
#include "vxp/formats/lod_points.h"
#include "vxp/formats/lod_points_codec.h"
#include "vxp/formats/lookup_pages.h"
#include "vxp/formats/materials.h"
#include "vxp/formats/metadata.h"
#include "vxp/formats/proxy_mesh.h"
#include "vxp/formats/surface_offsets.h"

namespace vxp {

namespace {

using nlohmann::json;

std::string kind_name(const SectionInfo& s) {
  auto name = pkg::section_kind_name(s.kind);
  return name.empty() ? "unknown(" + std::to_string(static_cast<std::uint32_t>(s.kind)) + ")" : std::string(name);
}

std::string human_bytes(double bytes) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  int unit = 0;
  while (bytes >= 1024.0 && unit < 4) {
    bytes /= 1024.0;
    ++unit;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, unit == 0 ? "%.0f %s" : "%.2f %s", bytes, units[unit]);
  return buf;
}

}  // namespace

json inspect_package(const PackageReader& reader) {
  json out;
  out["file"] = reader.path().string();
  out["format"] = {{"major", reader.major()}, {"minor", reader.minor()}};
  out["file_bytes"] = reader.file_size();

  json sections = json::array();
  for (const auto& s : reader.sections()) {
    json entry = {{"kind", kind_name(s)},
                  {"offset", s.offset},
                  {"stored_bytes", s.stored_size},
                  {"raw_bytes", s.raw_size},
                  {"codec", s.known ? std::string(pkg::codec_name(s.codec)) : "?"},
                  {"ratio", s.stored_size ? double(s.raw_size) / double(s.stored_size) : 0.0},
                  {"items", s.item_count},
                  {"required", (s.flags & pkg::kSectionRequired) != 0}};
    if (s.level != pkg::kNoLevel) entry["level"] = s.level;
    sections.push_back(entry);
  }
  out["sections"] = sections;

  out["levels"] = level_bytes(reader.sections());

  if (const auto materials = read_materials(reader)) {
    json list = json::array();
    for (const MaterialParameters& m : *materials)
      list.push_back({{"name", m.name},
                      {"base_color_factor", m.base_color_factor},
                      {"metallic", m.metallic},
                      {"roughness", m.roughness},
                      {"emissive", m.emissive}});
    out["materials"] = list;
  }

  if (reader.find(pkg::SectionKind::metadata)) {
    const Metadata m = read_metadata(reader);
    out["metadata"] = to_json(m);
    // The whole package (every level, all attributes) against the voxels of the finest level.
    if (const SectionInfo* finest = reader.find(pkg::SectionKind::lod_points, m.grid.finest_level);
        finest && finest->item_count > 0) {
      out["bytes_per_finest_voxel"] = double(reader.file_size()) / double(finest->item_count);
      // Each kind summed over every level, against the same voxels: where the package's bytes go.
      json by_kind = json::object();
      for (const auto& s : reader.sections()) {
        const std::string kind = kind_name(s);
        by_kind[kind] = by_kind.value(kind, 0.0) + double(s.stored_size) / double(finest->item_count);
      }
      out["bytes_per_finest_voxel_by_kind"] = by_kind;
    }
  }
  return out;
}

std::string format_inspection(const json& summary) {
  std::ostringstream os;
  os << summary["file"].get<std::string>() << "\n";
  os << "  format " << summary["format"]["major"] << "." << summary["format"]["minor"] << ", "
     << human_bytes(summary["file_bytes"].get<double>()) << ", " << summary["sections"].size() << " sections";
  if (summary.contains("bytes_per_finest_voxel")) {
    char bpv[64];
    std::snprintf(bpv, sizeof bpv, ", %.2f bytes per finest-level voxel",
                  summary["bytes_per_finest_voxel"].get<double>());
    os << bpv;
  }
  os << "\n";
  if (summary.contains("metadata")) {
    const auto& m = summary["metadata"];
    const auto& g = m["grid"];
    os << "  source      " << m["source"]["file"].get<std::string>() << "\n";
    os << "  bounds      " << m["source"]["bounds_min"].dump() << " .. " << m["source"]["bounds_max"].dump() << "\n";
    os << "  grid        finest level " << g["finest_level"] << " (" << (1ull << g["finest_level"].get<int>())
       << "^3), voxel size " << g["voxel_size"].dump() << ", origin " << g["origin"].dump() << "\n";
    for (auto& [stage, info] : m["stages"].items()) os << "  stage       " << stage << " " << info.dump() << "\n";
  }
  if (summary.contains("materials"))
    for (const auto& m : summary["materials"]) {
      char text[160];
      std::snprintf(text, sizeof text, "  material    %s: metallic %.3g, roughness %.3g, emissive %s, base colour %s\n",
                    m["name"].get<std::string>().c_str(), m["metallic"].get<double>(), m["roughness"].get<double>(),
                    m["emissive"].dump().c_str(), m["base_color_factor"].dump().c_str());
      os << text;
    }
  os << "\n  " << std::left;
  char line[256];
  std::snprintf(line, sizeof line, "%-22s %5s %12s %12s %6s %7s %12s\n", "section", "level", "raw", "stored", "codec",
                "ratio", "items");
  os << line;
  for (const auto& s : summary["sections"]) {
    std::snprintf(
        line, sizeof line, "  %-22s %5s %12s %12s %6s %6.2fx %12" PRIu64 "\n", s["kind"].get<std::string>().c_str(),
        s.contains("level") ? std::to_string(s["level"].get<std::uint32_t>()).c_str() : "-",
        human_bytes(s["raw_bytes"].get<double>()).c_str(), human_bytes(s["stored_bytes"].get<double>()).c_str(),
        s["codec"].get<std::string>().c_str(), s["ratio"].get<double>(), s["items"].get<std::uint64_t>());
    os << line;
  }
  if (!summary["levels"].empty()) {
    os << "\n  level       voxels    pages   bytes/voxel by section\n";
    for (const auto& l : summary["levels"]) {
      std::snprintf(line, sizeof line, "  %5u %12" PRIu64 " %8" PRIu64 "  ", l["level"].get<std::uint32_t>(),
                    l.value("voxels", std::uint64_t{0}), l.value("pages", std::uint64_t{0}));
      os << line;
      if (l.contains("bytes_per_voxel"))
        for (auto& [kind, bpv] : l["bytes_per_voxel"].items()) {
          std::snprintf(line, sizeof line, " %s %.2f", kind.c_str(), bpv.get<double>());
          os << line;
        }
      os << "\n";
    }
  }
  return os.str();
}

namespace {

// The decoded points of each level that has lod_points, decoded once for all the checks.
using PointsByLevel = std::map<std::uint32_t, std::vector<PointRecord>>;

// svo_nodes[l]: one mask per point of level l, each naming exactly the points of level l+1 in that cell.
std::uint64_t verify_svo_nodes(const PackageReader& reader, const PointsByLevel& points) {
  std::uint64_t checks = 0;
  for (std::uint32_t level : reader.levels(pkg::SectionKind::svo_nodes)) {
    const SectionInfo& section = *reader.find(pkg::SectionKind::svo_nodes, level);
    const std::string where = reader.where(section);
    const auto masks = reader.read(section);
    if (!reader.find(pkg::SectionKind::lod_points, level) || !reader.find(pkg::SectionKind::lod_points, level + 1)) {
      // Before extract-lod-points has run: the masks must at least agree with the next level's node count.
      std::uint64_t children = 0;
      for (std::size_t i = 0; i < masks.size(); ++i) {
        if (masks[i] == std::byte{0})
          throw Error(ErrorKind::bad_input, where + ": node " + std::to_string(i) + " has no child");
        children += std::popcount(static_cast<unsigned>(masks[i]));
      }
      if (const SectionInfo* next = reader.find(pkg::SectionKind::svo_nodes, level + 1);
          next && next->item_count != children)
        throw Error(ErrorKind::bad_input, where + ": the nodes name " + std::to_string(children) + " children, level " +
                                              std::to_string(level + 1) + " has " + std::to_string(next->item_count));
      checks += masks.size();
      continue;
    }
    const auto& parents = points.at(level);
    const auto& children = points.at(level + 1);
    if (masks.size() != parents.size())
      throw Error(ErrorKind::bad_input, where + ": " + std::to_string(masks.size()) + " nodes for " +
                                            std::to_string(parents.size()) + " points of the level");
    std::size_t next = 0;
    for (std::size_t i = 0; i < masks.size(); ++i) {
      const auto mask = static_cast<std::uint8_t>(masks[i]);
      if (mask == 0) throw Error(ErrorKind::bad_input, where + ": node " + std::to_string(i) + " has no child");
      for (std::uint32_t c = 0; c < 8; ++c) {
        if (!(mask >> c & 1)) continue;
        if (next >= children.size())
          throw Error(ErrorKind::bad_input, where + ": node " + std::to_string(i) + " names more children than level " +
                                                std::to_string(level + 1) + " has points");
        const auto& p = parents[i];
        const auto& q = children[next++];
        if (q.x != 2u * p.x + (c & 1) || q.y != 2u * p.y + (c >> 1 & 1) || q.z != 2u * p.z + (c >> 2))
          throw Error(ErrorKind::bad_input, where + ": child " + std::to_string(c) + " of node " + std::to_string(i) +
                                                " is not the next point of level " + std::to_string(level + 1));
      }
    }
    if (next != children.size())
      throw Error(ErrorKind::bad_input, where + ": the nodes name " + std::to_string(next) + " of the " +
                                            std::to_string(children.size()) + " points of level " +
                                            std::to_string(level + 1));
    checks += masks.size();
  }
  return checks;
}

// coarse_occupancy[l]: one set of block bits per stored page, set exactly where the page has a point.
std::uint64_t verify_coarse_occupancy(const PackageReader& reader, std::uint32_t level, const LookupPages& lookup) {
  const SectionInfo* section = reader.find(pkg::SectionKind::coarse_occupancy, level);
  if (!section) return 0;
  const auto& size = lookup.header().page_size;
  const std::array<std::uint32_t, 3> page_size = {size[0], size[1], size[2]};
  const CoarseOccupancy occupancy =
      decode_coarse_occupancy(reader.read(*section), page_size, lookup.entries().size(), reader.where(*section));
  for (std::size_t p = 0; p < occupancy.page_count; ++p) {
    const auto expected = coarse_occupancy_of_cells(occupancy.layout, page_size, lookup.read_page(lookup.entries()[p]));
    if (!std::equal(expected.begin(), expected.end(), occupancy.page(p).begin()))
      throw Error(ErrorKind::bad_input,
                  reader.where(*section) + ": block bits of page " + std::to_string(p) + " do not match its cells");
  }
  return occupancy.page_count;
}

}  // namespace

std::uint64_t verify_package(const PackageReader& reader) {
  std::uint64_t checks = 0;
  // The padding between sections, which no checksum covers: with the checksums below, every byte is checked.
  reader.verify_padding();
  ++checks;
  // Every section: checksum of the stored bytes, and (where this reader can) decoding to the raw size.
  for (const auto& s : reader.sections()) {
    if (s.known && s.codec != pkg::Codec::draco)
      reader.read(s);
    else
      reader.stored(s);
    ++checks;
  }
  const Metadata metadata = read_metadata(reader);
  ++checks;
  if (const auto* proxy = reader.find(pkg::SectionKind::proxy_mesh)) {
    const ProxyMesh mesh = decode_proxy_mesh(reader.read(*proxy), reader.where(*proxy));
    if (mesh.triangles.size() != proxy->item_count)
      throw Error(ErrorKind::bad_input, reader.where(*proxy) + ": " + std::to_string(mesh.triangles.size()) +
                                            " triangles, the TOC says " + std::to_string(proxy->item_count));
    ++checks;
  }
  for (std::uint32_t level : reader.levels(pkg::SectionKind::page_directory))
    if (!reader.find(pkg::SectionKind::lod_points, level))
      throw_bad_input(reader.path(), "page_directory[" + std::to_string(level) + "]",
                      "a lookup table without lod_points at its level");

  PointsByLevel points_by_level;
  for (std::uint32_t level : reader.levels(pkg::SectionKind::lod_points)) {
    const SectionInfo& section = *reader.find(pkg::SectionKind::lod_points, level);
    const std::string where = reader.where(section);
    if (level > metadata.grid.finest_level)
      throw Error(ErrorKind::bad_input, where + ": level is finer than the grid's finest level " +
                                            std::to_string(metadata.grid.finest_level));
    const auto& points = points_by_level[level] = read_lod_points(reader, level);
    const std::uint32_t cells = 1u << level;
    std::uint64_t previous = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const auto& p = points[i];
      if (p.x >= cells || p.y >= cells || p.z >= cells)
        throw Error(ErrorKind::bad_input, where + ": point " + std::to_string(i) + " lies outside the level's " +
                                              std::to_string(cells) + "^3 grid");
      const std::uint64_t key = morton_code(p.x, p.y, p.z);
      if (i > 0 && key <= previous)
        throw Error(ErrorKind::bad_input,
                    where + ": point " + std::to_string(i) + " breaks Morton order (or repeats a cell)");
      previous = key;
    }
    checks += points.size();

    if (!reader.find(pkg::SectionKind::page_directory, level)) continue;
    const LookupPages lookup(reader, level);
    const auto& size = lookup.header().page_size;
    std::uint64_t mapped = 0;
    for (const auto& entry : lookup.entries()) {
      const auto page = lookup.read_page(entry);
      const std::string page_where = where + ": lookup page (" + std::to_string(entry.page[0]) + ", " +
                                     std::to_string(entry.page[1]) + ", " + std::to_string(entry.page[2]) + ")";
      std::uint32_t filled = 0;
      for (std::uint32_t z = 0; z < size[2]; ++z)
        for (std::uint32_t y = 0; y < size[1]; ++y)
          for (std::uint32_t x = 0; x < size[0]; ++x) {
            const std::uint32_t id = page[(std::size_t(z) * size[1] + y) * size[0] + x];
            if (id == kEmptyCell) continue;
            ++filled;
            const std::uint32_t cx = entry.page[0] * size[0] + x, cy = entry.page[1] * size[1] + y,
                                cz = entry.page[2] * size[2] + z;
            if (id >= points.size())
              throw Error(ErrorKind::bad_input, page_where + ": cell (" + std::to_string(cx) + ", " +
                                                    std::to_string(cy) + ", " + std::to_string(cz) + ") names point " +
                                                    std::to_string(id) + " of " + std::to_string(points.size()));
            if (id < entry.first_point || id >= entry.first_point + entry.point_count)
              throw Error(ErrorKind::bad_input,
                          page_where + ": point " + std::to_string(id) + " lies outside the page's point range");
            const auto& p = points[id];
            if (p.x != cx || p.y != cy || p.z != cz)
              throw Error(ErrorKind::bad_input, page_where + ": cell (" + std::to_string(cx) + ", " +
                                                    std::to_string(cy) + ", " + std::to_string(cz) + ") names point " +
                                                    std::to_string(id) + " which lies in another cell");
          }
      if (filled != entry.point_count)
        throw Error(ErrorKind::bad_input, page_where + ": " + std::to_string(filled) +
                                              " non-empty cells, directory says " + std::to_string(entry.point_count));
      mapped += filled;
      checks += page.size();
    }
    if (mapped != points.size())
      throw Error(ErrorKind::bad_input, where + ": the lookup table maps " + std::to_string(mapped) + " of " +
                                            std::to_string(points.size()) + " points");
    checks += verify_coarse_occupancy(reader, level, lookup);
  }
  for (std::uint32_t level : reader.levels(pkg::SectionKind::surface_offsets))
    checks += verify_surface_offsets(reader, level);
  // Every point's material names an entry of the materials section, where there is one.
  if (const auto materials = read_materials(reader)) {
    for (const auto& [level, points] : points_by_level)
      for (std::size_t i = 0; i < points.size(); ++i)
        if (points[i].material >= materials->size())
          throw Error(ErrorKind::bad_input, reader.where(*reader.find(pkg::SectionKind::lod_points, level)) +
                                                ": point " + std::to_string(i) + " has material " +
                                                std::to_string(points[i].material) + ", the materials section holds " +
                                                std::to_string(materials->size()));
    checks += 1;
  }
  checks += verify_svo_nodes(reader, points_by_level);
  return checks;
}

namespace {

using ExportMesh = OpenMesh::TriMesh_ArrayKernelT<>;

void write_mesh_file(ExportMesh& mesh, const std::filesystem::path& output, OpenMesh::IO::Options options) {
  write_atomically(output, [&](const std::filesystem::path& temporary) {
    if (!OpenMesh::IO::write_mesh(mesh, temporary.string(), options))
      throw_environment(output, "OpenMesh could not write the file");
  });
}

void extract_proxy(const PackageReader& reader, const Metadata& metadata, const std::filesystem::path& output) {
  const auto* section = reader.find(pkg::SectionKind::proxy_mesh);
  if (!section) throw_bad_input(reader.path(), "proxy_mesh", "the package has no proxy (run simplify-proxy)");
  const ProxyMesh proxy = decode_proxy_mesh(reader.read(*section), reader.where(*section));
  ExportMesh mesh;
  std::vector<ExportMesh::VertexHandle> vertices;
  for (const auto& p : proxy.positions) {
    auto o = metadata.grid.normalized_to_object({p[0], p[1], p[2]});
    vertices.push_back(mesh.add_vertex(ExportMesh::Point(float(o[0]), float(o[1]), float(o[2]))));
  }
  for (const auto& t : proxy.triangles) mesh.add_face(vertices[t[0]], vertices[t[1]], vertices[t[2]]);
  write_mesh_file(mesh, output, OpenMesh::IO::Options::Default);
}

void extract_points(const PackageReader& reader, const Metadata& metadata, std::uint32_t level,
                    const std::filesystem::path& output) {
  const auto* section = reader.find(pkg::SectionKind::lod_points, level);
  if (!section)
    throw_bad_input(reader.path(), "lod_points[" + std::to_string(level) + "]", "the package has no such level");
  if (level > metadata.grid.finest_level)
    throw_bad_input(reader.path(), section->label(),
                    "level is finer than the grid's finest level " + std::to_string(metadata.grid.finest_level));
  if (output.extension() != ".ply") throw Error(ErrorKind::usage, output.string() + ": points are written as .ply");
  const auto records = read_lod_points(reader, level);
  ExportMesh mesh;
  mesh.request_vertex_normals();
  mesh.request_vertex_colors();
  const double scale = std::ldexp(1.0, static_cast<int>(metadata.grid.finest_level - level));
  const std::uint32_t cells = 1u << level;
  for (const auto& r : records) {
    if (r.x >= cells || r.y >= cells || r.z >= cells)
      throw_bad_input(reader.path(), section->label(), "a point lies outside the level's grid");
    const Point p = decode_point(r);
    const auto o =
        metadata.grid.voxel_to_object({(p.cell.x + 0.5) * scale, (p.cell.y + 0.5) * scale, (p.cell.z + 0.5) * scale});
    auto v = mesh.add_vertex(ExportMesh::Point(float(o[0]), float(o[1]), float(o[2])));
    mesh.set_normal(v, ExportMesh::Normal(p.normal.x, p.normal.y, p.normal.z));
    mesh.set_color(v, ExportMesh::Color(p.srgba.r, p.srgba.g, p.srgba.b));
  }
  write_mesh_file(
      mesh, output,
      OpenMesh::IO::Options::Binary | OpenMesh::IO::Options::VertexNormal | OpenMesh::IO::Options::VertexColor);
}

}  // namespace

void extract_section(const PackageReader& reader, const std::string& what, const std::filesystem::path& output) {
  const Metadata metadata = read_metadata(reader);
  if (what == "metadata") {
    const auto* section = reader.find(pkg::SectionKind::metadata);
    const auto bytes = reader.read(*section);
    write_atomically(output, [&](const std::filesystem::path& temporary) {
      std::ofstream file(temporary, std::ios::binary);
      file.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
      if (!file.flush()) throw_environment(output, "cannot write");
    });
  } else if (what == "proxy") {
    const auto ext = output.extension();
    if (ext != ".obj" && ext != ".ply")
      throw Error(ErrorKind::usage, output.string() + ": the proxy is written as .obj or .ply");
    extract_proxy(reader, metadata, output);
  } else if (what.rfind("points:", 0) == 0) {
    const std::string level_text = what.substr(7);
    char* end = nullptr;
    const unsigned long level = std::strtoul(level_text.c_str(), &end, 10);
    if (level_text.empty() || *end != 0 || level > pkg::kMaxLevel)
      throw Error(ErrorKind::usage, "--extract points:LEVEL needs a level number, got '" + level_text + "'");
    extract_points(reader, metadata, static_cast<std::uint32_t>(level), output);
  } else {
    throw Error(ErrorKind::usage, "--extract takes metadata, proxy or points:LEVEL, not '" + what + "'");
  }
}

}  // namespace vxp
