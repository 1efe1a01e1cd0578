#include "vxp/runtime/gpu_point_cloud.h"

#include <epoxy/gl.h>

#include "gpu_contracts.h"
#include "vxp/formats/error.h"
#include "vxp/formats/lod_points.h"
#include "vxp/formats/lod_points_codec.h"
#include "vxp/formats/package_reader.h"
#include "vxp/runtime/gl_check.h"
#include "vxp/runtime/shader_program.h"

namespace vxp {

static_assert(sizeof(PointRecord) == POINT_RECORD_WORDS * 4, "point_record.glsl reads the records in place");
static_assert(sizeof(GpuDecodedPoint) == DECODED_POINT_BYTES, "points_decode.comp DecodedPoint");

DecodedPoints decode_points(const PackageReader& reader, std::uint32_t level) {
  const SectionInfo* section = reader.find(pkg::SectionKind::lod_points, level);
  if (!section)
    throw_bad_input(reader.path(), "lod_points[" + std::to_string(level) + "]", "the package has no such level");
  DecodedPoints points;
  points.level = level;
  points.where = reader.where(*section);
  points.records = read_lod_points(reader, level);
  points.count = points.records.size();
  // glDispatchCompute counts groups in 32 bits and lookup ids are 32-bit; one level fits either way.
  if (points.count > 0xFFFFFFFEull)
    throw_bad_input(reader.path(), section->label(), "more than 2^32 - 2 points in one level");
  return points;
}

GpuPointCloud::GpuPointCloud(const DecodedPoints& points) : count_(points.count), level_(points.level) {
  GLint max_texels = 0;
  glGetIntegerv(GL_MAX_TEXTURE_BUFFER_SIZE, &max_texels);
  if (count_ * POINT_RECORD_WORDS > static_cast<std::uint64_t>(max_texels))
    throw Error(ErrorKind::environment, points.where + ": " + std::to_string(count_) +
                                            " points are more than this driver's buffer textures hold (" +
                                            std::to_string(max_texels / POINT_RECORD_WORDS) +
                                            "); draw a coarser level");
  const auto& records = points.records;
  bytes_ = std::max<std::uint64_t>(records.size() * sizeof(PointRecord), 20);
  glCreateBuffers(1, &records_);
  glNamedBufferStorage(records_, static_cast<GLsizeiptr>(bytes_), records.empty() ? nullptr : records.data(), 0);
  glCreateTextures(GL_TEXTURE_BUFFER, 1, &texture_);
  glTextureBuffer(texture_, GL_R32UI, records_);
  check_gl("glTextureBuffer(point records)");
}

GpuPointCloud::~GpuPointCloud() {
  glDeleteTextures(1, &texture_);
  glDeleteBuffers(1, &records_);
}

std::vector<GpuDecodedPoint> GpuPointCloud::download_decoded() const {
  std::vector<GpuDecodedPoint> out(count_);
  if (count_ == 0) return out;
  GLuint decoded = 0;
  glCreateBuffers(1, &decoded);
  glNamedBufferStorage(decoded, static_cast<GLsizeiptr>(count_ * sizeof(GpuDecodedPoint)), nullptr, 0);
  const ShaderProgram decode({"points_decode.comp"});
  decode.use();
  glUniform1ui(decode.uniform("point_count"), static_cast<GLuint>(count_));
  glUniform1ui(decode.uniform("level"), level_);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_POINTS_DECODE_RECORDS, records_);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_POINTS_DECODE_OUTPUT, decoded);
  glDispatchCompute(static_cast<GLuint>((count_ + 63) / 64), 1, 1);
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  glGetNamedBufferSubData(decoded, 0, static_cast<GLsizeiptr>(out.size() * sizeof(GpuDecodedPoint)), out.data());
  glDeleteBuffers(1, &decoded);
  check_gl("points_decode");
  return out;
}

}  // namespace vxp
