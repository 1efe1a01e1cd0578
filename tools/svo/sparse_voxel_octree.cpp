#include "sparse_voxel_octree.h"

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <bit>
#include <glm/geometric.hpp>
#include <string>

#include "vxp/formats/error.h"
#include "vxp/formats/lod_points.h"
#include "vxp/formats/package_layout.h"

namespace vxp {

namespace {

std::string cell_name(glm::u32vec3 c) {
  return "voxel (" + std::to_string(c.x) + ", " + std::to_string(c.y) + ", " + std::to_string(c.z) + ")";
}

}  // namespace

glm::vec3 SvoCell::normal() const {
  const float length = glm::length(normal_sum);
  return length > 0 ? normal_sum / length : glm::vec3(0, 0, 1);
}

SvoCell finest_cell(const FinestVoxel& v) {
  SvoCell cell;
  cell.normal_sum = v.normal;
  cell.albedo_sum = v.albedo;
  cell.uv = v.uv;
  cell.weight = 1;
  cell.material = v.material;
  cell.foot_sum = v.centroid;
  return cell;
}

void ParentAccumulator::add(unsigned child, const SvoCell& c) {
  mask_ |= std::uint8_t(1u << child);
  sum_.normal_sum += c.normal_sum;
  sum_.albedo_sum += c.albedo_sum;
  sum_.weight += c.weight;
  // The child's centre is half a child cell from the parent's on each axis; a parent cell is two children.
  const glm::vec3 centre(float(child & 1) - 0.5f, float(child >> 1 & 1) - 0.5f, float(child >> 2) - 0.5f);
  sum_.foot_sum += 0.5f * (float(c.weight) * centre + c.foot_sum);
  if (c.weight > heaviest_weight_) {
    heaviest_weight_ = c.weight;
    heaviest_normal_sum_ = c.normal_sum;
    sum_.uv = c.uv;
    sum_.material = c.material;
  }
}

SvoCell ParentAccumulator::finish() const {
  SvoCell cell = sum_;
  if (glm::length(cell.normal_sum) < 0.25f * float(cell.weight)) {
    SvoCell heaviest;
    heaviest.normal_sum = heaviest_normal_sum_;
    cell.normal_sum = heaviest.normal() * float(cell.weight);
  }
  return cell;
}

SparseVoxelOctree build_svo(std::span<const FinestVoxel> voxels, std::uint32_t finest_level) {
  if (finest_level > pkg::kMaxLevel)
    throw Error(ErrorKind::usage,
                "level " + std::to_string(finest_level) + " is above " + std::to_string(pkg::kMaxLevel));
  SparseVoxelOctree svo;
  svo.finest_level = finest_level;
  svo.levels.resize(finest_level + 1);

  // The finest level: sort voxel indices by Morton code.
  const std::uint32_t cells = 1u << finest_level;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> order(voxels.size());
  tbb::parallel_for(std::size_t(0), voxels.size(), [&](std::size_t i) {
    const auto& c = voxels[i].cell;
    if (c.x >= cells || c.y >= cells || c.z >= cells)
      throw Error(ErrorKind::bad_input, cell_name(c) + " lies outside the level-" + std::to_string(finest_level) +
                                            " grid of " + std::to_string(cells) + "^3");
    order[i] = {morton_code(c.x, c.y, c.z), static_cast<std::uint32_t>(i)};
  });
  tbb::parallel_sort(order.begin(), order.end());
  SvoLevel& finest = svo.levels[finest_level];
  finest.codes.resize(order.size());
  finest.cells.resize(order.size());
  tbb::parallel_for(std::size_t(0), order.size(), [&](std::size_t i) {
    if (i > 0 && order[i].first == order[i - 1].first)
      throw Error(ErrorKind::bad_input, cell_name(voxels[order[i].second].cell) + " is given twice");
    finest.codes[i] = order[i].first;
    finest.cells[i] = finest_cell(voxels[order[i].second]);
  });

  // Coarser levels: children of one parent are consecutive in Morton order (the code's top bits).
  for (std::uint32_t level = finest_level; level-- > 0;) {
    const SvoLevel& child = svo.levels[level + 1];
    SvoLevel& parent = svo.levels[level];
    for (std::size_t i = 0; i < child.codes.size();) {
      const std::uint64_t code = child.codes[i] >> 3;
      ParentAccumulator parent_cell;
      for (; i < child.codes.size() && (child.codes[i] >> 3) == code; ++i)
        parent_cell.add(static_cast<unsigned>(child.codes[i] & 7), child.cells[i]);
      parent.codes.push_back(code);
      parent.cells.push_back(parent_cell.finish());
      parent.child_masks.push_back(parent_cell.mask());
    }
  }
  return svo;
}

}  // namespace vxp
