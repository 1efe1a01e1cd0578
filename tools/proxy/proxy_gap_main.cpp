// vxp-proxy-gap PACKAGE [LEVEL...]: the gap (proxy_gap.h) of the proxy that serves each level (all levels if none
// are named), as JSON on stdout, one object per level with the proxy's triangle count and section. Works on any
// package a reader opens: a 2.0 package's one whole-object proxy is measured against every level it serves.
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>

#include "level_occupancy.h"
#include "proxy_gap.h"
#include "proxy_stage.h"
#include "vxp/formats/error.h"
#include "vxp/formats/package_reader.h"
#include "vxp/formats/proxy_mesh.h"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: vxp-proxy-gap PACKAGE [LEVEL...] [--rays N]\n");
    return 1;
  }
  try {
    const vxp::PackageReader reader(argv[1]);
    std::vector<std::uint32_t> levels;
    vxp::GapOptions options;
    for (int i = 2; i < argc; ++i) {
      const std::string arg = argv[i];
      if (arg == "--rays" && i + 1 < argc)
        options.rays_per_axis = std::uint32_t(std::stoul(argv[++i]));
      else
        levels.push_back(std::uint32_t(std::stoul(arg)));
    }
    if (levels.empty()) levels = reader.levels(vxp::pkg::SectionKind::lod_points);
    nlohmann::json out = nlohmann::json::array();
    for (const std::uint32_t level : levels) {
      const auto cells = vxp::read_level_cells(reader, level);
      const vxp::LevelOccupancy occupancy(level, cells);
      const vxp::SectionInfo* section = vxp::proxy_section_for_level(reader, level);
      const vxp::ProxyMesh proxy = vxp::read_proxy_for_level(reader, level);
      nlohmann::json entry = vxp::gap_json(vxp::measure_proxy_gap(proxy, occupancy, options));
      entry["proxy_section"] = section->label();
      entry["triangles"] = proxy.triangles.size();
      out.push_back(std::move(entry));
    }
    std::cout << out.dump(2) << "\n";
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vxp-proxy-gap: %s\n", e.what());
    return 1;
  }
  return 0;
}
