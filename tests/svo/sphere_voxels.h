// The analytic sphere of test_support.h as finest voxels for build_svo, in a shuffled order (the octree
// must not depend on the order it is given).
#pragma once

#include <algorithm>
#include <random>
#include <vector>

#include "test_support.h"
#include "tools/svo/sparse_voxel_octree.h"

namespace vxp::test {

inline std::vector<FinestVoxel> sphere_voxels(std::uint32_t level) {
  std::vector<FinestVoxel> out;
  for (const auto& p : sphere_points(level)) {
    FinestVoxel v;
    v.cell = p.cell;
    v.normal = p.normal;
    v.uv = p.uv;
    v.albedo = glm::vec3(p.srgba) / 255.0f;
    v.material = p.material;
    out.push_back(v);
  }
  std::mt19937 rng(5);
  std::shuffle(out.begin(), out.end(), rng);
  return out;
}

}  // namespace vxp::test
