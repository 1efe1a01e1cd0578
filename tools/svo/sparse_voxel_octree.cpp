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
    const FinestVoxel& v = voxels[order[i].second];
    finest.codes[i] = order[i].first;
    finest.cells[i] = SvoCell{v.normal, v.albedo, v.uv, 1, v.material};
  });

  // Coarser levels: children of one parent are consecutive in Morton order (the code's top bits).
  for (std::uint32_t level = finest_level; level-- > 0;) {
    const SvoLevel& child = svo.levels[level + 1];
    SvoLevel& parent = svo.levels[level];
    for (std::size_t i = 0; i < child.codes.size();) {
      const std::uint64_t code = child.codes[i] >> 3;
      SvoCell cell;
      std::uint8_t mask = 0;
      const SvoCell* heaviest = nullptr;
      for (; i < child.codes.size() && (child.codes[i] >> 3) == code; ++i) {
        const SvoCell& c = child.cells[i];
        mask |= std::uint8_t(1u << (child.codes[i] & 7));
        cell.normal_sum += c.normal_sum;
        cell.albedo_sum += c.albedo_sum;
        cell.weight += c.weight;
        if (!heaviest || c.weight > heaviest->weight) heaviest = &c;
      }
      cell.uv = heaviest->uv;
      cell.material = heaviest->material;
      if (glm::length(cell.normal_sum) < 0.25f * float(cell.weight))
        cell.normal_sum = heaviest->normal() * float(cell.weight);
      parent.codes.push_back(code);
      parent.cells.push_back(cell);
      parent.child_masks.push_back(mask);
    }
  }
  return svo;
}

}  // namespace vxp
