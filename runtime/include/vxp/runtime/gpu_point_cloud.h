// The voxel point cloud of one level on the GPU: the package's lod_points decoded into 20-byte
// records and read by the render passes through a buffer texture (shaders/point_fetch.glsl),
// which decode each record where they use it. download_decoded() runs the points_decode compute pass, the
// same GLSL decoder, into float attributes for tests and tools.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec4.hpp>

#include "vxp/formats/lod_points.h"

namespace vxp {

class PackageReader;

// One decoded point as the GPU writes it (std430, 64 bytes).
struct GpuDecodedPoint {
  glm::vec4 position;  // xyz: cell centre in normalized object space [-1,1]^3; w: material id
  glm::vec4 normal;    // xyz: unit normal
  glm::vec4 uv;        // xy: texture coordinates
  glm::vec4 srgba;     // base colour, sRGB-encoded, in [0,1]
};

// lod_points[level] read, checksum verified and decoded into the 20-byte records the GPU reads: CPU work
// only, so a streaming runtime does it off the render thread. Throws vxp::Error (bad_input) for a missing or
// damaged section.
struct DecodedPoints {
  std::uint32_t level = 0;
  std::uint64_t count = 0;
  std::vector<PointRecord> records;
  std::string where;  // the section, for messages
};
DecodedPoints decode_points(const PackageReader& reader, std::uint32_t level);

class GpuPointCloud {
 public:
  // Uploads decoded points; needs a current GL 4.5 context. Throws vxp::Error (environment) for more points
  // than the driver's largest buffer texture holds (GL_MAX_TEXTURE_BUFFER_SIZE / 5).
  explicit GpuPointCloud(const DecodedPoints& points);
  // decode_points, then upload.
  GpuPointCloud(const PackageReader& reader, std::uint32_t level) : GpuPointCloud(decode_points(reader, level)) {}
  ~GpuPointCloud();
  GpuPointCloud(const GpuPointCloud&) = delete;
  GpuPointCloud& operator=(const GpuPointCloud&) = delete;

  std::uint64_t size() const { return count_; }
  std::uint32_t level() const { return level_; }
  unsigned records_buffer() const { return records_; }   // the packed records
  unsigned records_texture() const { return texture_; }  // R32UI buffer texture over them, 5 texels a point
  std::uint64_t gpu_bytes() const { return bytes_; }

  // Decodes every record on the GPU and reads the float attributes back (for tests and tools; slow,
  // synchronizes, allocates 64 bytes a point for the call).
  std::vector<GpuDecodedPoint> download_decoded() const;

 private:
  std::uint64_t count_ = 0;
  std::uint32_t level_ = 0;
  std::uint64_t bytes_ = 0;
  unsigned records_ = 0;
  unsigned texture_ = 0;
};

}  // namespace vxp
