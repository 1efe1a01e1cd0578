// The simplify-proxy stage's work: a proxy for every level of the object, each enclosing every occupied cell of
// its level and close to it, so that the SSBVB filter starts each ray a few cells before the voxels at any level.
//
// - Levels 0 .. proxy_level (at most 8): meshed from their own cells and decimated without breaking enclosure
//   (enclosing_proxy.h); independent, so built in parallel.
// - Each finer level L: tightened from the proxy of L - 1 (proxy_tightening.h), in order.
// - Every proxy is then checked exactly against its level's cells (enclosure_check.h: closed and oriented, no
//   triangle meets a cell, winding number 1 at every cell). A tightened proxy that fails is replaced by the
//   proxy of L - 1, which encloses level L too (method "coarser"); a meshed one cannot fail (its mesh was checked
//   and its decimation keeps enclosure), and if it did the stage would throw rather than write it.
//
// Measured (Bunny, 2 cores): see docs/BENCHMARKS.md and the stage's record (metadata "stages"), which holds
// each level's method, triangles, check and (with measure_gap) gap (the stage's --json output adds seconds).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "enclosing_proxy.h"
#include "enclosure_check.h"
#include "proxy_gap.h"
#include "proxy_tightening.h"
#include "vxp/formats/proxy_mesh.h"

namespace vxp {

struct LevelProxy {
  std::uint32_t level = 0;
  ProxyMesh mesh;
  std::string method;  // "meshed", "tightened", or "coarser" (the tightened proxy failed its check)
  EnclosureReport enclosure;
  std::optional<EnclosureReport> refused;  // method "coarser": the check the tightened proxy failed
  std::optional<MeshedProxyReport> meshed;
  std::optional<TightenReport> tightened;
  std::optional<ProxyGap> gap;  // with ProxyOptions::measure_gap
  double seconds = 0;           // building and checking it (and measuring its gap)
};

// `level_codes[l]`: the occupied cells of level l = 0 .. finest, ascending Morton codes (each level the parents
// of the next). Throws vxp::Error (bad_input) for an object without voxels.
std::vector<LevelProxy> build_level_proxies(std::span<const std::span<const std::uint64_t>> level_codes,
                                            const ProxyOptions& options);

// The stage's record: {"version", "parameters", "result": {"levels": [...]}} for metadata "stages".
nlohmann::json level_proxies_record(const ProxyOptions& options, const std::vector<LevelProxy>& proxies);

}  // namespace vxp
