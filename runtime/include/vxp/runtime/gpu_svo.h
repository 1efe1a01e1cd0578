// The sparse voxel octree of one level on the GPU, for the `raytrace` baseline (shaders/raytrace.comp,
// the traversal in shaders/svo_traversal.glsl after Laine & Karras 2010).
//
// One SSBO of uvec2(child_mask, first_child), levels 0 .. level-1 one after the other (node 0 is the
// root). The children of node i are numbered from first_child in increasing child offset c = x + 2y + 4z
// (SPEC.md, "svo_nodes"): child c is at first_child + popcount(child_mask & ((1 << c) - 1)). For nodes
// of levels below level-1 that number is a node of this buffer; for nodes of level-1 it is the point id
// at `level` (the record's index in lod_points[level]), since the package numbers both in Morton order.
//
// Two degenerate shapes keep the shader free of special buffers: for level 0 the buffer holds one entry
// whose x is 1 iff the root cell (point 0) is occupied; for an empty object it holds one entry (0, 0),
// a root with no children. Either way node_count() is 0.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>

#include "vxp/formats/package_layout.h"

namespace vxp {

class PackageReader;
class ShaderProgram;

class GpuSvo {
 public:
  // The SSBO binding of `SvoNodes` in svo_traversal.glsl.
  static constexpr unsigned kBinding = 14;  // BINDING_SVO_NODES of shaders/gpu_contracts.glsl
  // The package's deepest level; svo_traversal.glsl's stack (SVO_MAX_LEVEL) holds one node per level.
  static constexpr std::uint32_t kMaxLevel = pkg::kMaxLevel;

  // Reads svo_nodes[0 .. level-1] (checksums verified) and uploads them; needs a current GL 4.5
  // context. Throws vxp::Error: bad_input naming the file and section for a missing level, a mask count
  // that is not the previous level's popcount sum, a node without children, more than 2^32 - 2 nodes
  // or points, a point count that disagrees with lod_points[level] where the package has it, or a level
  // above kMaxLevel; environment for GL (e.g. a buffer above GL_MAX_SHADER_STORAGE_BLOCK_SIZE).
  GpuSvo(const PackageReader& reader, std::uint32_t level);
  ~GpuSvo();
  GpuSvo(const GpuSvo&) = delete;
  GpuSvo& operator=(const GpuSvo&) = delete;

  unsigned buffer() const { return buffer_; }  // SSBO of uvec2(child_mask, first_child)
  std::uint32_t level() const { return level_; }
  std::uint64_t node_count() const { return node_count_; }  // octree nodes of levels 0 .. level-1
  std::uint64_t leaf_count() const { return leaf_count_; }  // occupied cells (point ids) at `level`
  std::uint64_t gpu_bytes() const { return gpu_bytes_; }

  // Binds the buffer at kBinding and sets the program's `svo_level` uniform (the program need not be
  // current).
  void bind(const ShaderProgram& program) const;

  // Reads the buffer back (for tests and tools; slow, synchronizes).
  std::vector<glm::uvec2> download_nodes() const;

 private:
  std::uint32_t level_ = 0;
  std::uint64_t node_count_ = 0;
  std::uint64_t leaf_count_ = 0;
  std::uint64_t gpu_bytes_ = 0;
  unsigned buffer_ = 0;
};

}  // namespace vxp
