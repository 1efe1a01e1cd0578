#include "tools/svo/octree_stream.h"

#include <glm/geometric.hpp>

#include "tools/svo/package_sections.h"
#include "vxp/formats/surface_offsets.h"

namespace vxp {

void LevelRun::clear() {
  codes.clear();
  records.clear();
  offsets.clear();
  child_masks.clear();
}

PointRecord point_record(std::uint64_t code, const SvoCell& cell) {
  Point p;
  p.cell = glm::u16vec3(morton_decode(code));
  p.normal = cell.normal();
  p.uv = cell.uv;
  const glm::vec3 albedo = cell.albedo();
  p.srgba = {linear_to_srgb8(albedo.r), linear_to_srgb8(albedo.g), linear_to_srgb8(albedo.b), 255};
  p.material = cell.material;
  return encode_point(p);
}

std::int8_t surface_offset(const SvoCell& cell, const PointRecord& record, const RecordOptions& options) {
  const glm::vec3 n = decode_octahedral(normal_at_rest(record.normal, options.normal_bits));
  return quantize_surface_offset(glm::dot(glm::dvec3(cell.foot()), glm::dvec3(n)));
}

void append_cell(LevelRun& run, const LevelCell& c, bool with_mask, const RecordOptions& options) {
  const PointRecord record = point_record(c.code, c.cell);
  run.codes.push_back(c.code);
  run.records.push_back(record);
  run.offsets.push_back(surface_offset(c.cell, record, options));
  if (with_mask) run.child_masks.push_back(c.child_mask);
}

namespace {

// Parents of consecutive cells in Morton order (children of one parent are consecutive).
void reduce(std::span<const LevelCell> children, std::vector<LevelCell>& parents) {
  parents.clear();
  for (std::size_t i = 0; i < children.size();) {
    const std::uint64_t code = children[i].code >> 3;
    ParentAccumulator parent;
    for (; i < children.size() && (children[i].code >> 3) == code; ++i)
      parent.add(static_cast<unsigned>(children[i].code & 7), children[i].cell);
    parents.push_back({code, parent.finish(), parent.mask()});
  }
}

}  // namespace

void build_subtree(std::span<const LevelCell> finest, unsigned depth, const RecordOptions& options,
                   SubtreeLevels& out) {
  out.runs.resize(depth);
  for (auto& run : out.runs) run.clear();
  if (finest.empty()) return;
  thread_local std::vector<LevelCell> buffers[2];
  std::span<const LevelCell> current = finest;
  for (unsigned k = 0;; ++k) {
    if (k == depth) {
      out.root = current.front();  // one cell: the subtree's root
      return;
    }
    LevelRun& run = out.runs[k];
    run.codes.reserve(current.size());
    run.records.reserve(current.size());
    run.offsets.reserve(current.size());
    if (k > 0) run.child_masks.reserve(current.size());
    for (const LevelCell& c : current) append_cell(run, c, /*with_mask=*/k > 0, options);
    std::vector<LevelCell>& parents = buffers[k % 2];
    reduce(current, parents);
    current = parents;
  }
}

CoarseLevels::CoarseLevels(std::uint32_t base_level, const RecordOptions& options)
    : base_(base_level), options_(options), runs_(base_level + 1), open_(base_level) {}

void CoarseLevels::add(const LevelCell& root) { push(base_, root); }

void CoarseLevels::push(std::uint32_t level, const LevelCell& cell) {
  append_cell(runs_[level], cell, true, options_);
  if (level == 0) return;
  Open& parent = open_[level - 1];
  const std::uint64_t code = cell.code >> 3;
  if (parent.active && parent.code != code) {
    const LevelCell done{parent.code, parent.parent.finish(), parent.parent.mask()};
    parent = Open{};
    push(level - 1, done);
  }
  parent.active = true;
  parent.code = code;
  parent.parent.add(static_cast<unsigned>(cell.code & 7), cell.cell);
}

void CoarseLevels::finish() {
  for (std::uint32_t level = base_; level-- > 0;) {
    Open& parent = open_[level];
    if (!parent.active) continue;
    const LevelCell done{parent.code, parent.parent.finish(), parent.parent.mask()};
    parent = Open{};
    push(level, done);
  }
}

}  // namespace vxp
