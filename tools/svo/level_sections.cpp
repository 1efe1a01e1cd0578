#include "tools/svo/level_sections.h"

#include <tbb/parallel_for.h>

#include <string>

#include "tools/common/interrupt.h"
#include "tools/common/stage_clock.h"
#include "vxp/formats/error.h"
#include "vxp/formats/package_writer.h"
#include "vxp/formats/surface_offsets.h"
#include "vxp/formats/zstd_stream.h"

namespace vxp {

struct LevelSections::Level {
  LodPointsEncoder points;
  std::vector<std::int8_t> offsets;
  std::vector<std::uint8_t> masks;
  std::optional<LookupLevelBuilder> lookup;
  std::vector<PointRecord> kept;
  std::uint64_t count = 0;
  // Filled by write().
  std::vector<std::byte> points_stored, offsets_stored, masks_stored;
  std::uint64_t points_raw = 0;
  pkg::Codec offsets_codec = pkg::Codec::none;

  Level(std::uint32_t level, const LevelSectionsOptions& o) : points(level, o.normal_bits) {
    if (o.lookup) lookup.emplace(level, o.lookup_options);
  }
};

LevelSections::LevelSections(std::uint32_t finest_level, const LevelSectionsOptions& options)
    : finest_(finest_level), options_(options) {
  if (finest_level > pkg::kMaxLevel)
    throw Error(ErrorKind::usage,
                "level " + std::to_string(finest_level) + " is above " + std::to_string(pkg::kMaxLevel));
  check_lookup_options(options.lookup_options);
  for (std::uint32_t level = 0; level <= finest_level; ++level)
    levels_.push_back(std::make_unique<Level>(level, options));
}

LevelSections::~LevelSections() = default;

void LevelSections::append(std::uint32_t level, const LevelRun& run, StageClock* clock) {
  append(level, std::span(&run, 1), clock);
}

void LevelSections::append(std::uint32_t finest_of_runs, std::span<const LevelRun> runs, StageClock* clock) {
  auto level_of = [&](std::size_t k) -> Level& { return *levels_.at(finest_of_runs - k); };
  if (options_.lod_points) {
    StageClock::Scope scope(clock, "extract-lod-points");
    for (std::size_t k = 0; k < runs.size(); ++k) {
      Level& l = level_of(k);
      l.points.append(runs[k].codes, runs[k].records);
      l.offsets.insert(l.offsets.end(), runs[k].offsets.begin(), runs[k].offsets.end());
    }
  }
  if (options_.svo_nodes) {
    StageClock::Scope scope(clock, "build-svo");
    for (std::size_t k = 0; k < runs.size(); ++k)
      if (finest_of_runs - k < finest_) {
        Level& l = level_of(k);
        l.masks.insert(l.masks.end(), runs[k].child_masks.begin(), runs[k].child_masks.end());
      }
  }
  if (options_.lookup) {
    StageClock::Scope scope(clock, "bake-lookup");
    for (std::size_t k = 0; k < runs.size(); ++k) level_of(k).lookup->append(runs[k].codes);
  }
  for (std::size_t k = 0; k < runs.size(); ++k) {
    Level& l = level_of(k);
    if (static_cast<int>(finest_of_runs - k) <= options_.keep_records_up_to)
      l.kept.insert(l.kept.end(), runs[k].records.begin(), runs[k].records.end());
    if (options_.keep_finest_codes && finest_of_runs - k == finest_)
      finest_codes_.insert(finest_codes_.end(), runs[k].codes.begin(), runs[k].codes.end());
    l.count += runs[k].size();
  }
}

std::uint64_t LevelSections::count(std::uint32_t level) const { return levels_.at(level)->count; }

const std::vector<PointRecord>& LevelSections::records(std::uint32_t level) const { return levels_.at(level)->kept; }

void LevelSections::compress_points(StageClock* clock) {
  if (!options_.lod_points) return;
  StageClock::ProcessScope scope(clock, "extract-lod-points");  // zstd's threads
  for (std::uint32_t level = finest_ + 1; level-- > 0;) {
    throw_if_interrupted();
    Level& l = *levels_[level];
    const auto pieces = l.points.raw_pieces();
    l.points_raw = l.points.raw_size();
    if (options_.points_codec == pkg::Codec::zstd) {
      l.points_stored = zstd_compress_pieces(pieces, kPointsZstdLevel, std::max(1, options_.zstd_workers));
    } else {
      l.points_stored.reserve(l.points_raw);
      for (const auto piece : pieces) l.points_stored.insert(l.points_stored.end(), piece.begin(), piece.end());
    }
    l.points = LodPointsEncoder(level, options_.normal_bits);  // its planes are no longer needed
  }
}

void LevelSections::write(PackageWriter& writer, StageClock* clock) {
  // The lookup pages on TBB's threads, then the points on zstd's, then the small sections.
  if (options_.lookup) {
    StageClock::ProcessScope scope(clock, "bake-lookup");
    for (auto& l : levels_) l->lookup->encode();
  }
  compress_points(clock);
  if (options_.svo_nodes) {
    StageClock::ProcessScope scope(clock, "build-svo");
    tbb::parallel_for(std::uint32_t(0), finest_, [&](std::uint32_t level) {
      Level& l = *levels_[level];
      l.masks_stored = encode(pkg::Codec::zstd, std::as_bytes(std::span(l.masks)));
    });
    for (std::uint32_t level = 0; level < finest_; ++level) {
      Level& l = *levels_[level];
      writer.add_encoded({pkg::SectionKind::svo_nodes, level, 0, 0, l.masks.size(), pkg::Codec::zstd,
                          pkg::kSectionRequired, 0, l.masks.size(), true},
                         l.masks_stored);
      std::vector<std::byte>().swap(l.masks_stored);
    }
  }
  if (options_.lod_points) {
    StageClock::ProcessScope scope(clock, "extract-lod-points");
    tbb::parallel_for(std::uint32_t(0), finest_ + 1, [&](std::uint32_t level) {
      Level& l = *levels_[level];
      // Offsets are nearly random along Morton order: where zstd does not shrink them they are stored as is.
      const auto raw = encode_surface_offsets(l.offsets, level, checksum(l.points_stored));
      l.offsets_stored = encode(options_.points_codec, raw, kPointsZstdLevel);
      l.offsets_codec = options_.points_codec;
      if (l.offsets_stored.size() >= raw.size()) {
        l.offsets_stored = raw;
        l.offsets_codec = pkg::Codec::none;
      }
    });
    for (std::uint32_t level = 0; level <= finest_; ++level) {
      Level& l = *levels_[level];
      writer.add_encoded({pkg::SectionKind::lod_points, level, 0, 0, l.points_raw, options_.points_codec,
                          pkg::kSectionRequired, 0, l.count, true},
                         l.points_stored);
      std::vector<std::byte>().swap(l.points_stored);
    }
    for (std::uint32_t level = 0; level <= finest_; ++level) {
      Level& l = *levels_[level];
      // Optional (no required flag): a 2.0 reader skips it.
      writer.add_encoded(
          {pkg::SectionKind::surface_offsets, level, 0, 0, sizeof(SurfaceOffsetsHeader) + l.offsets.size(),
           l.offsets_codec, 0, 0, l.offsets.size(), true},
          l.offsets_stored);
      std::vector<std::byte>().swap(l.offsets_stored);
    }
  }
  if (options_.lookup) {
    StageClock::ProcessScope scope(clock, "bake-lookup");
    for (auto& l : levels_) l->lookup->write(writer);
  }
}

void append_octree(LevelSections& sections, const SparseVoxelOctree& svo, const RecordOptions& options) {
  LevelRun run;
  for (std::uint32_t level = 0; level <= svo.finest_level; ++level) {
    const SvoLevel& cells = svo.levels[level];
    run.clear();
    for (std::size_t i = 0; i < cells.codes.size(); ++i) {
      const std::uint8_t mask = level < svo.finest_level ? cells.child_masks[i] : 0;
      append_cell(run, {cells.codes[i], cells.cells[i], mask}, level < svo.finest_level, options);
    }
    sections.append(level, run);
  }
}

}  // namespace vxp
