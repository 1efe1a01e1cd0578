#include "level_proxies.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>

#include "level_occupancy.h"
#include "vxp/formats/error.h"
#include "vxp/version.h"

namespace vxp {

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void check_and_measure(LevelProxy& proxy, const LevelOccupancy& occupancy, const ProxyOptions& options) {
  proxy.enclosure = check_enclosure(proxy.mesh, occupancy);
  if (options.measure_gap && proxy.enclosure.encloses()) proxy.gap = measure_proxy_gap(proxy.mesh, occupancy);
}

nlohmann::json decimation_json(const DecimationReport& d) {
  return {{"triangles_before", d.triangles_before},   {"triangles", d.triangles},       {"collapses", d.collapses},
          {"refused_enclosure", d.refused_enclosure}, {"refused_fold", d.refused_fold}, {"target_met", d.target_met}};
}

}  // namespace

std::vector<LevelProxy> build_level_proxies(std::span<const std::span<const std::uint64_t>> level_codes,
                                            const ProxyOptions& options) {
  if (level_codes.empty() || level_codes.back().empty())
    throw Error(ErrorKind::bad_input, "the object has no voxels to enclose");
  const std::uint32_t finest = std::uint32_t(level_codes.size() - 1);
  const std::uint32_t meshed_to = std::min({options.proxy_level, finest, 8u});
  std::vector<LevelProxy> proxies(finest + 1);

  // The meshed levels, in parallel (the finest of them takes most of the time).
  tbb::parallel_for(std::uint32_t(0), meshed_to + 1, [&](std::uint32_t level) {
    const auto start = std::chrono::steady_clock::now();
    LevelProxy& p = proxies[level];
    p.level = level;
    p.method = "meshed";
    MeshedProxyReport report;
    p.mesh = build_meshed_proxy(level_codes[level], level, options, &report);
    p.meshed = report;
    const LevelOccupancy occupancy(level, level_codes[level]);
    check_and_measure(p, occupancy, options);
    if (!p.enclosure.encloses())
      throw Error(ErrorKind::environment,
                  "the meshed proxy of level " + std::to_string(level) + " does not enclose its cells (" +
                      std::to_string(p.enclosure.triangles_touching) + " triangles touch one, " +
                      std::to_string(p.enclosure.cells_outside) + " cells outside): a bug, not bad input");
    p.seconds = seconds_since(start);
  });

  // The tightened levels, each from the one below, kept out of the object's inside as the meshed level sees it.
  const std::vector<std::uint64_t> inside = interior_cells(level_codes[meshed_to], meshed_to, options.closing);
  const LevelOccupancy interior(meshed_to, inside);
  TightenOptions tighten;
  tighten.interior = &interior;
  tighten.clearance = options.clearance;
  for (std::uint32_t level = meshed_to + 1; level <= finest; ++level) {
    const auto start = std::chrono::steady_clock::now();
    LevelProxy& p = proxies[level];
    const LevelProxy& coarser = proxies[level - 1];
    p.level = level;
    p.method = "tightened";
    const LevelOccupancy occupancy(level, level_codes[level]);
    TightenReport report;
    // Twice the triangles of the level below at most: as many as the meshed level's target, doubled per level.
    TightenOptions at_level = tighten;
    if (options.target_triangles)
      at_level.max_triangles = std::uint32_t(std::min<std::uint64_t>(
          std::uint64_t(options.target_triangles) << std::min(level - meshed_to, 16u), 1u << 24));
    p.mesh = tighten_proxy(coarser.mesh, occupancy, at_level, &report);
    p.tightened = report;
    check_and_measure(p, occupancy, options);
    if (!p.enclosure.encloses()) {
      // The coarser proxy encloses this level's cells too (each lies in a cell of level - 1).
      p.method = "coarser";
      p.refused = p.enclosure;
      p.mesh = coarser.mesh;
      check_and_measure(p, occupancy, options);
      if (!p.enclosure.encloses())
        throw Error(ErrorKind::environment, "the proxy of level " + std::to_string(level - 1) +
                                                " does not enclose level " + std::to_string(level) +
                                                ": a bug, not bad input");
    }
    p.seconds = seconds_since(start);
  }
  return proxies;
}

// No times in the record: it is stored in the package, whose bytes are the same for the same input and options.
nlohmann::json level_proxies_record(const ProxyOptions& options, const std::vector<LevelProxy>& proxies) {
  nlohmann::json levels = nlohmann::json::array();
  for (const auto& p : proxies) {
    nlohmann::json l = {{"level", p.level},
                        {"method", p.method},
                        {"triangles", p.mesh.triangles.size()},
                        {"vertices", p.mesh.positions.size()},
                        {"enclosure",
                         {{"closed", p.enclosure.closed},
                          {"triangles_touching", p.enclosure.triangles_touching},
                          {"cells_checked", p.enclosure.cells_checked},
                          {"cells_outside", p.enclosure.cells_outside}}}};
    if (p.meshed)
      l["meshed"] = {{"margin", p.meshed->margin},
                     {"mesh_adaptivity", p.meshed->mesh_adaptivity},
                     {"triangles_meshed", p.meshed->triangles_meshed},
                     {"decimation", decimation_json(p.meshed->decimation)}};
    if (p.tightened)
      l["tightened"] = {
          {"triangles_before", p.tightened->triangles_before}, {"triangles", p.tightened->triangles},
          {"edges_split", p.tightened->edges_split},           {"pulled_back", p.tightened->pulled_back},
          {"rounds_undone", p.tightened->rounds_undone},       {"mean_move_cells", p.tightened->mean_move}};
    if (p.refused)
      l["refused"] = {{"closed", p.refused->closed},
                      {"triangles_touching", p.refused->triangles_touching},
                      {"cells_checked", p.refused->cells_checked},
                      {"cells_outside", p.refused->cells_outside}};
    if (p.gap) l["gap"] = gap_json(*p.gap);
    levels.push_back(std::move(l));
  }
  // The whole-object proxy (proxy_stage.h) is the meshed one of proxy_level: its figures head the record.
  const LevelProxy& whole = proxies[std::min<std::size_t>(options.proxy_level, proxies.size() - 1)];
  nlohmann::json result = {{"proxy_level", whole.level}, {"triangles", whole.mesh.triangles.size()}};
  if (whole.meshed) {
    result["margin"] = whole.meshed->margin;
    result["mesh_adaptivity"] = whole.meshed->mesh_adaptivity;
    result["target_met"] = whole.meshed->decimation.target_met;
  }
  result["levels"] = std::move(levels);
  return {{"version", VXP_VERSION_STRING},
          {"parameters",
           {{"proxy_level", options.proxy_level},
            {"target_triangles", options.target_triangles},
            {"margin", options.margin},
            {"mesh_adaptivity", options.mesh_adaptivity},
            {"clearance", options.clearance}}},
          {"result", std::move(result)}};
}

}  // namespace vxp
