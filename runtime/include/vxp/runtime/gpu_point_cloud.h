// The voxel point cloud of one level on the GPU, compact: what the passes read per point, and nothing else.
//   surface  32 bits a point: the octahedral normal, 12 bits a component (the precision the package stores them
//            at by default), and the offset of the voxel's surface plane from the cell centre, 8 bits;
//   colour   16 bits (RGB565, sRGB) a point where the level's colours differ, else one uniform colour;
//   material 8 or 16 bits a point where its materials differ, else one uniform material.
// Position comes from the cell, which every pass that reads a point knows (the SSBVB slot, the octree's hit); the
// points mode alone, which draws every point with no lookup, also uploads each point's cell (8 bytes, with_cells).
// So the SSBVB holds 4 bytes a voxel of an uncoloured level (6 of a coloured one) in points, beside the lookup.
// Each array is a buffer texture (shaders/point_fetch.glsl), so a level may hold as many points as the driver's
// buffer textures have texels (134 M on llvmpipe and current NVIDIA drivers). download_decoded() runs
// points_decode.comp, the same GLSL decoder, into float attributes for tests and tools.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec4.hpp>

#include "vxp/formats/lod_points.h"
#include "vxp/formats/surface_offsets.h"

namespace vxp {

class PackageReader;
class ShaderProgram;

// One decoded point as the GPU writes it (std430, 64 bytes).
struct GpuDecodedPoint {
  glm::vec4 position;  // xyz: cell centre in normalized object space [-1,1]^3; w: material id
  glm::vec4 normal;    // xyz: unit normal; w: surface plane offset, in cells along the normal
  glm::vec4 srgba;     // base colour, sRGB-encoded, in [0,1] (alpha 1)
  glm::vec4 reserved;
};

// The GPU's 32-bit surface word of a record: its normal at 12 bits a component, and `offset` (the surface plane's
// offset from the cell centre along the normal: the package's surface_offsets byte, in units of
// kSurfaceOffsetUnit cells, vxp/formats/surface_offsets.h).
std::uint32_t gpu_surface_word(const PointRecord& record, std::int8_t offset);
// An RGB565 colour from an sRGB RGBA8 one (R in the low byte), rounding.
std::uint16_t gpu_colour(std::uint32_t srgba);

// lod_points[level] read, checksum verified, decoded and packed as the GPU holds it: CPU work only, so a streaming
// runtime does it off the render thread. Throws vxp::Error (bad_input) for a missing or damaged section.
struct DecodedPoints {
  std::uint32_t level = 0;
  std::uint64_t count = 0;
  std::vector<std::uint32_t> surface;   // per point
  std::vector<std::uint16_t> colour;    // per point, or empty: every point is uniform_srgba
  std::vector<std::uint16_t> material;  // per point, or empty: every point is uniform_material
  std::uint32_t uniform_srgba = 0xFFFFFFFFu;
  std::uint32_t uniform_material = 0;
  std::vector<std::uint16_t> cells;  // x, y, z, 0 per point (with_cells only)
  bool surface_offsets = false;      // the level has them (else every plane passes through its cell's centre)
  std::string where;                 // the section, for messages
};
DecodedPoints decode_points(const PackageReader& reader, std::uint32_t level, bool with_cells = false);

// The coarsest level drawn with surface slabs. A cell of levels 0 and 1 (one cell, eight) holds most of the
// object, a closed surface's normals cancel in it, and its one plane says little of where the surface is: the
// Bunny at level 0 with slabs of 0.15 cells leaves 31% of its silhouette's inside empty, at level 1 0.7%, from
// level 2 on none (and covers it better than the cubes from level 1 on: IoU 0.73 against 0.43 at level 2).
inline constexpr std::uint32_t kSurfaceSlabMinLevel = 2;

class GpuPointCloud {
 public:
  // Uploads decoded points; needs a current GL 4.5 context. Throws vxp::Error (environment) for more points than
  // the driver's buffer textures hold.
  explicit GpuPointCloud(const DecodedPoints& points);
  // What uploading `points` will take, in bytes (a streaming budget plans with it).
  static std::uint64_t planned_gpu_bytes(const DecodedPoints& points);
  // decode_points, then upload.
  GpuPointCloud(const PackageReader& reader, std::uint32_t level, bool with_cells = false)
      : GpuPointCloud(decode_points(reader, level, with_cells)) {}
  ~GpuPointCloud();
  GpuPointCloud(const GpuPointCloud&) = delete;
  GpuPointCloud& operator=(const GpuPointCloud&) = delete;

  std::uint64_t size() const { return count_; }
  std::uint32_t level() const { return level_; }
  bool has_cells() const { return textures_[3] != 0; }
  std::uint64_t gpu_bytes() const { return bytes_; }
  // Binds the buffer textures of point_fetch.glsl and sets its uniforms and surface_slab.glsl's on `program`
  // (which must be in use): `surface_slab_cells` (RenderSettings) where the level has surface offsets and is at
  // least kSurfaceSlabMinLevel, else 0 (the whole cube: without offsets the plane through the centre says nothing
  // of where the surface is).
  void bind(const ShaderProgram& program, float surface_slab_cells) const;

  // Decodes every point on the GPU and reads the float attributes back (for tests and tools; needs with_cells;
  // slow, synchronizes, allocates 64 bytes a point for the call).
  std::vector<GpuDecodedPoint> download_decoded() const;

 private:
  std::uint64_t count_ = 0;
  std::uint32_t level_ = 0;
  std::uint64_t bytes_ = 0;
  std::uint32_t uniform_srgba_ = 0, uniform_material_ = 0;
  bool material_bytes_ = false;  // materials as 8-bit texels
  bool surface_offsets_ = false;
  unsigned buffers_[4] = {};     // surface, colour, material, cells (0 where absent)
  unsigned textures_[4] = {};
};

}  // namespace vxp
