#include "vxp/runtime/gpu_point_cloud.h"

#include <epoxy/gl.h>

#include "vxp/formats/error.h"
#include "vxp/formats/lod_points.h"
#include "vxp/formats/package_reader.h"
#include "vxp/runtime/gl_check.h"
#include "vxp/runtime/shader_program.h"

namespace vxp {

GpuPointCloud::GpuPointCloud(const PackageReader& reader, std::uint32_t level) : level_(level) {
  const SectionInfo* section = reader.find(pkg::SectionKind::lod_points, level);
  if (!section)
    throw_bad_input(reader.path(), "lod_points[" + std::to_string(level) + "]", "the package has no such level");
  const auto raw = reader.read(*section);
  const auto records = point_records(raw, section->item_count, reader.where(*section));
  count_ = records.size();
  // glDispatchCompute counts groups in 32 bits and lookup ids are 32-bit; one level fits either way.
  if (count_ > 0xFFFFFFFEull)
    throw_bad_input(reader.path(), section->label(), "more than 2^32 - 2 points in one level");

  glCreateBuffers(1, &records_);
  glNamedBufferStorage(records_, static_cast<GLsizeiptr>(std::max<std::uint64_t>(raw.size(), 4)), raw.data(), 0);
  glCreateBuffers(1, &decoded_);
  glNamedBufferStorage(decoded_, static_cast<GLsizeiptr>(std::max<std::uint64_t>(count_, 1) * sizeof(GpuDecodedPoint)),
                       nullptr, 0);
  check_gl("glNamedBufferStorage(point cloud)");
  if (count_ == 0) return;

  // Compiled per upload: a program belongs to one context, and a level is uploaded once per load.
  const ShaderProgram decode({"points_decode.comp"});
  decode.use();
  glUniform1ui(decode.uniform("point_count"), static_cast<GLuint>(count_));
  glUniform1ui(decode.uniform("level"), level);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, records_);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, decoded_);
  glDispatchCompute(static_cast<GLuint>((count_ + 63) / 64), 1, 1);
  glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_VERTEX_ATTRIB_ARRAY_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
  check_gl("glDispatchCompute(points_decode)");
}

GpuPointCloud::~GpuPointCloud() {
  const GLuint buffers[2] = {records_, decoded_};
  glDeleteBuffers(2, buffers);
}

std::vector<GpuDecodedPoint> GpuPointCloud::download_decoded() const {
  std::vector<GpuDecodedPoint> out(count_);
  if (count_ == 0) return out;
  glGetNamedBufferSubData(decoded_, 0, static_cast<GLsizeiptr>(out.size() * sizeof(GpuDecodedPoint)), out.data());
  check_gl("glGetNamedBufferSubData(decoded points)");
  return out;
}

}  // namespace vxp
