// The voxel point cloud of one level on the GPU: the package's lod_points records uploaded as they are
// stored (20 bytes a point), and expanded by the points_decode compute pass into float attributes.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec4.hpp>

namespace vxp {

class PackageReader;

// One decoded point as the GPU writes it (std430, 64 bytes).
struct GpuDecodedPoint {
  glm::vec4 position;  // xyz: cell centre in normalized object space [-1,1]^3; w: material id
  glm::vec4 normal;    // xyz: unit normal
  glm::vec4 uv;        // xy: texture coordinates
  glm::vec4 srgba;     // base colour, sRGB-encoded, in [0,1]
};

class GpuPointCloud {
 public:
  // Reads only lod_points[level] of the package (checksum verified) and uploads it; needs a current
  // GL 4.5 context. Throws vxp::Error: bad_input for a missing or damaged section, environment for GL.
  GpuPointCloud(const PackageReader& reader, std::uint32_t level);
  ~GpuPointCloud();
  GpuPointCloud(const GpuPointCloud&) = delete;
  GpuPointCloud& operator=(const GpuPointCloud&) = delete;

  std::uint64_t size() const { return count_; }
  std::uint32_t level() const { return level_; }
  unsigned records_buffer() const { return records_; }  // SSBO of packed records
  unsigned decoded_buffer() const { return decoded_; }  // SSBO of GpuDecodedPoint
  std::uint64_t gpu_bytes() const { return count_ * (20 + sizeof(GpuDecodedPoint)); }

  // Reads the decoded attributes back (for tests and tools; slow, synchronizes).
  std::vector<GpuDecodedPoint> download_decoded() const;

 private:
  std::uint64_t count_ = 0;
  std::uint32_t level_ = 0;
  unsigned records_ = 0;
  unsigned decoded_ = 0;
};

}  // namespace vxp
