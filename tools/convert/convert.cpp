// vxp convert: the stages of convert.h, in order, as named steps.
#include "tools/convert/convert.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <map>

#include "tools/common/interrupt.h"
#include "tools/common/level_bytes.h"
#include "tools/common/ordered_pipeline.h"
#include "tools/common/progress.h"
#include "tools/common/stage_clock.h"
#include "tools/proxy/proxy_stage.h"
#include "tools/svo/level_sections.h"
#include "tools/svo/octree_stream.h"
#include "tools/svo/package_stages.h"
#include "tools/voxelize/surface_voxelizer.h"
#include "tools/voxelize/voxelize.h"
#include "vxp/formats/error.h"
#include "vxp/formats/materials.h"
#include "vxp/formats/metadata.h"
#include "vxp/formats/package_writer.h"
#include "vxp/formats/proxy_mesh.h"
#include "vxp/version.h"

namespace vxp {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// The stages (convert.h), in order, with the phase whose end is the last time each worked.
struct StageName {
  const char* stage;
  const char* phase;
};
constexpr StageName kStages[] = {{"voxelize", "stream"},   {"octree", "stream"},
                                 {"build-svo", "write"},   {"extract-lod-points", "write"},
                                 {"bake-lookup", "write"}, {"simplify-proxy", "simplify-proxy"}};

// Wall-clock phases (with the peak memory after each) and CPU time per stage.
struct StageTimes {
  StageClock cpu;
  nlohmann::json phases = nlohmann::json::array();
  Clock::time_point start = Clock::now();
  void phase(const char* name) {
    phases.push_back({{"phase", name}, {"seconds", seconds_since(start)}, {"peak_rss_bytes_after", peak_rss_bytes()}});
    start = Clock::now();
  }
  // Each stage's CPU seconds (summed over threads) and the peak memory after its last phase.
  nlohmann::json stages() const {
    const auto totals = cpu.totals();
    nlohmann::json out = nlohmann::json::array();
    for (const StageName& s : kStages) {
      double seconds = 0;
      for (const auto& [name, t] : totals)
        if (name == s.stage) seconds = t;
      std::uint64_t peak = 0;
      for (const auto& p : phases)
        if (p["phase"] == s.phase) peak = p["peak_rss_bytes_after"];
      out.push_back({{"stage", s.stage}, {"cpu_seconds", seconds}, {"peak_rss_bytes_after", peak}});
    }
    return out;
  }
};

unsigned thread_count() {
  return static_cast<unsigned>(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
}

// The package's metadata: the grid and bounds the voxelizer chose, the stages' records.
Metadata metadata_of(const SurfaceVoxelizer& voxelizer, const std::string& source,
                     const ConversionParameters& parameters, const nlohmann::json& convert_record) {
  Metadata m;
  m.source_file = source;
  m.bounds_min = voxelizer.bounds_min();
  m.bounds_max = voxelizer.bounds_max();
  m.grid = voxelizer.grid();
  m.stages["voxelize"] = {
      {"version", VXP_VERSION_STRING},
      {"parameters", {{"level", m.grid.finest_level}, {"solid", false}, {"texture", parameters.texture}}}};
  m.stages["build-svo"] = build_svo_record();
  m.stages["extract-lod-points"] = lod_points_record(parameters.points_codec, kDefaultNormalBits);
  m.stages["bake-lookup"] = bake_lookup_record(parameters.lookup);
  if (!convert_record.is_null()) m.stages["convert"] = convert_record;
  return m;
}

// voxelize -> octree -> sections: each tile voxelized and reduced to its subtree's levels on any thread, the
// subtrees appended to the sections in Morton order, the tiles' roots reduced to the levels above them.
void stream_levels(const SurfaceVoxelizer& voxelizer, LevelSections& sections, const RecordOptions& records,
                   Progress* progress, StageClock& cpu) {
  const std::uint32_t finest = voxelizer.grid().finest_level;
  const unsigned depth = static_cast<unsigned>(voxelizer.tile_bits());
  CoarseLevels coarse(finest - depth, records);
  // Reused by each thread from tile to tile.
  struct Scratch {
    std::vector<SurfaceVoxel> voxels;
    std::vector<LevelCell> cells;
  };
  tbb::enumerable_thread_specific<Scratch> scratch;
  ordered_pipeline<SubtreeLevels>(
      voxelizer.tile_count(), 4 * std::max(1u, thread_count()),
      [&](std::size_t tile) {
        Scratch& s = scratch.local();
        std::vector<SurfaceVoxel>& voxels = s.voxels;
        voxels.clear();
        {
          StageClock::Scope scope(&cpu, "voxelize");
          voxelizer.voxelize_tile(tile, voxels, progress);
        }
        StageClock::Scope scope(&cpu, "octree");
        std::vector<LevelCell>& cells = s.cells;
        cells.resize(voxels.size());
        for (std::size_t i = 0; i < voxels.size(); ++i) {
          const SurfaceVoxel& v = voxels[i];
          FinestVoxel f;
          f.normal = v.normal;
          f.uv = v.uv;
          f.albedo = v.albedo;
          f.material = static_cast<std::uint16_t>(std::clamp(v.material, 0, 65535));
          f.centroid = v.centroid;
          cells[i] = {v.code, finest_cell(f), 0};
        }
        SubtreeLevels subtree;
        build_subtree(cells, depth, records, subtree);
        return subtree;
      },
      [&](std::size_t, SubtreeLevels subtree) {
        sections.append(finest, subtree.runs, &cpu);
        StageClock::Scope scope(&cpu, "octree");
        coarse.add(subtree.root);
      });
  {
    StageClock::Scope scope(&cpu, "octree");
    coarse.finish();
  }
  for (std::uint32_t level = 0; level <= finest - depth; ++level) sections.append(level, coarse.runs()[level], &cpu);
}

}  // namespace

nlohmann::json convert_soup(const TriangleSoup& soup, const std::string& source, const std::filesystem::path& output,
                            const ConversionParameters& parameters, const nlohmann::json& convert_record,
                            const ConversionHooks& hooks) {
  const auto start = Clock::now();
  StageTimes times;
  const unsigned threads = std::max(1u, thread_count());

  // voxelize (the triangles prepared and binned into tiles here; the tiles are voxelized as they stream).
  VoxelizeOptions voxelize_options;
  voxelize_options.level = parameters.level;
  std::optional<SurfaceVoxelizer> voxelizer;
  {
    StageClock::Scope scope(&times.cpu, "voxelize");
    voxelizer.emplace(soup, voxelize_options, source);
  }
  const std::uint32_t finest = voxelizer->grid().finest_level;
  LevelSectionsOptions sections_options;
  sections_options.points_codec = parameters.points_codec;
  sections_options.lookup_options = parameters.lookup;
  sections_options.keep_finest_codes = true;  // every level's proxy is built from them
  sections_options.zstd_workers = static_cast<int>(threads);
  LevelSections sections(finest, sections_options);
  const RecordOptions records{.normal_bits = sections_options.normal_bits};

  // voxelize, octree, sections: streamed.
  {
    Progress progress("voxelize", soup.triangle_count(), hooks.show_progress);
    stream_levels(*voxelizer, sections, records, &progress, times.cpu);
  }
  const VoxelizeStats stats = voxelizer->stats();
  Metadata metadata = metadata_of(*voxelizer, source, parameters, convert_record);
  voxelizer.reset();  // the prepared triangles and the tile bins
  times.phase("stream");

  // simplify-proxy.
  std::vector<LevelProxy> proxies;
  {
    StageClock::Scope scope(&times.cpu, "simplify-proxy");
    throw_if_interrupted();
    proxies = build_proxies_from_finest(sections.take_finest_codes(), finest, parameters.proxy);
  }
  metadata.stages["simplify-proxy"] = level_proxies_record(parameters.proxy, proxies);
  times.phase("simplify-proxy");

  // write.
  PackageWriter writer(output);
  sections.write(writer, &times.cpu);
  if (const auto materials = package_materials(soup); !materials.empty()) write_materials(writer, materials);
  throw_if_interrupted();
  add_proxy_sections(writer, proxies, parameters.proxy);
  write_metadata(writer, metadata);
  const std::vector<SectionInfo> toc = writer.commit();
  times.phase("write");

  const std::uint64_t voxels = sections.count(finest);
  const std::uint64_t package_bytes = std::filesystem::file_size(output);
  return {
      {"output", output.string()},
      {"level", finest},
      {"voxels", voxels},
      {"thin_sheet_voxels", stats.thin_sheet_voxels},
      {"skipped_non_finite_triangles", stats.skipped_non_finite},
      {"skipped_degenerate_triangles", stats.skipped_degenerate},
      {"package_bytes", package_bytes},
      {"bytes_per_finest_voxel", voxels ? double(package_bytes) / double(voxels) : 0.0},
      {"seconds", seconds_since(start)},
      {"peak_rss_bytes", peak_rss_bytes()},
      {"threads", threads},
      {"stages", times.stages()},
      {"phases", times.phases},
      {"levels", level_bytes(toc)},
  };
}

nlohmann::json convert_mesh(const std::filesystem::path& input, const std::filesystem::path& output,
                            const ConversionParameters& parameters, const ConversionHooks& hooks) {
  const auto start = Clock::now();
  // Fingerprint before reading, so that an input rewritten during the conversion reads as changed later.
  const nlohmann::json record = provenance_record(input, parameters);
  const double cpu_start = StageClock::process_cpu_seconds();
  ImportOptions import_options;
  import_options.texture = parameters.texture;
  const TriangleSoup soup = import_mesh(input, import_options);
  if (hooks.warning)
    for (const auto& warning : soup.warnings) hooks.warning(warning);
  const double import_cpu = StageClock::process_cpu_seconds() - cpu_start;
  const double import_seconds = seconds_since(start);
  const std::uint64_t import_peak = peak_rss_bytes();
  throw_if_interrupted();

  nlohmann::json report = convert_soup(soup, input.string(), output, parameters, record, hooks);
  report["input"] = input.string();
  report["triangles"] = soup.triangle_count();
  report["warnings"] = soup.warnings;
  report["seconds"] = seconds_since(start);
  report["stages"].insert(
      report["stages"].begin(),
      nlohmann::json{{"stage", "import"}, {"cpu_seconds", import_cpu}, {"peak_rss_bytes_after", import_peak}});
  report["phases"].insert(
      report["phases"].begin(),
      nlohmann::json{{"phase", "import"}, {"seconds", import_seconds}, {"peak_rss_bytes_after", import_peak}});
  return report;
}

}  // namespace vxp
