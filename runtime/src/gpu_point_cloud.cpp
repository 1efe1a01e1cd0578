#include "vxp/runtime/gpu_point_cloud.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <cmath>

#include "gpu_contracts.h"
#include "vxp/formats/error.h"
#include "vxp/formats/lod_points.h"
#include "vxp/formats/lod_points_codec.h"
#include "vxp/formats/package_reader.h"
#include "vxp/runtime/gl_check.h"
#include "vxp/runtime/shader_program.h"

namespace vxp {

static_assert(sizeof(GpuDecodedPoint) == DECODED_POINT_BYTES, "points_decode.comp DecodedPoint");

namespace {

// A snorm16 component at 12 bits: the package's default precision at rest, so nothing is lost there.
std::uint32_t snorm12(std::uint16_t bits) {
  const double s = std::max(-32767.0, double(static_cast<std::int16_t>(bits)));
  return static_cast<std::uint32_t>(static_cast<std::int32_t>(std::lround(s * 2047.0 / 32767.0))) & 0xFFFu;
}

GLuint make_texture_buffer(GLenum format, const void* data, std::size_t bytes, GLuint& buffer) {
  glCreateBuffers(1, &buffer);
  const std::uint32_t none = 0;
  glNamedBufferStorage(buffer, GLsizeiptr(std::max<std::size_t>(bytes, 4)), bytes ? data : &none, 0);
  GLuint texture = 0;
  glCreateTextures(GL_TEXTURE_BUFFER, 1, &texture);
  glTextureBuffer(texture, format, buffer);
  return texture;
}

}  // namespace

std::uint32_t gpu_surface_word(const PointRecord& record, std::int8_t offset) {
  return snorm12(record.normal & 0xFFFFu) | (snorm12(record.normal >> 16) << 12) |
         (std::uint32_t(static_cast<std::uint8_t>(offset)) << 24);
}

std::uint16_t gpu_colour(std::uint32_t srgba) {
  const auto channel = [&](int shift, int bits) {
    const double c = double((srgba >> shift) & 0xFFu) / 255.0;
    return static_cast<std::uint16_t>(std::lround(c * ((1 << bits) - 1)));
  };
  return static_cast<std::uint16_t>(channel(0, 5) | (channel(8, 6) << 5) | (channel(16, 5) << 11));
}

DecodedPoints decode_points(const PackageReader& reader, std::uint32_t level, bool with_cells) {
  const SectionInfo* section = reader.find(pkg::SectionKind::lod_points, level);
  if (!section)
    throw_bad_input(reader.path(), "lod_points[" + std::to_string(level) + "]", "the package has no such level");
  DecodedPoints points;
  points.level = level;
  points.where = reader.where(*section);
  // The surface offsets place each point's fragment on its surface plane; a package without them (2.0, or
  // stale offsets) draws the planes through the cell centres.
  const LodLevel lod = read_lod_level(reader, level);
  const std::vector<PointRecord>& records = lod.records;
  points.count = records.size();
  // glDispatchCompute counts groups in 32 bits and lookup ids are 32-bit; one level fits either way.
  if (points.count > 0xFFFFFFFEull)
    throw_bad_input(reader.path(), section->label(), "more than 2^32 - 2 points in one level");
  points.surface.resize(records.size());
  points.surface_offsets = !lod.surface_offsets.empty();
  for (std::size_t i = 0; i < records.size(); ++i)
    points.surface[i] = gpu_surface_word(records[i], lod.surface_offsets.empty() ? 0 : lod.surface_offsets[i]);
  // Colours and materials go to the GPU only where they differ between points.
  const bool one_colour = std::all_of(records.begin(), records.end(), [&](const PointRecord& r) {
    return (r.srgba & 0xFFFFFFu) == (records.front().srgba & 0xFFFFFFu);
  });
  const bool one_material = std::all_of(records.begin(), records.end(),
                                        [&](const PointRecord& r) { return r.material == records.front().material; });
  if (!records.empty()) {
    points.uniform_srgba = records.front().srgba;
    points.uniform_material = records.front().material;
  }
  if (!one_colour) {
    points.colour.resize(records.size());
    for (std::size_t i = 0; i < records.size(); ++i) points.colour[i] = gpu_colour(records[i].srgba);
  }
  if (!one_material) {
    points.material.resize(records.size());
    for (std::size_t i = 0; i < records.size(); ++i) points.material[i] = records[i].material;
  }
  if (with_cells) {
    points.cells.resize(records.size() * 4);
    for (std::size_t i = 0; i < records.size(); ++i) {
      points.cells[4 * i] = records[i].x;
      points.cells[4 * i + 1] = records[i].y;
      points.cells[4 * i + 2] = records[i].z;
    }
  }
  return points;
}

namespace {
bool materials_fit_bytes(const DecodedPoints& points) {
  return !points.material.empty() && *std::max_element(points.material.begin(), points.material.end()) < 256;
}
}  // namespace

std::uint64_t GpuPointCloud::planned_gpu_bytes(const DecodedPoints& points) {
  return std::max<std::uint64_t>(points.surface.size() * 4, 4) + points.colour.size() * 2 +
         points.material.size() * (materials_fit_bytes(points) ? 1 : 2) + points.cells.size() * 2;
}

GpuPointCloud::GpuPointCloud(const DecodedPoints& points)
    : count_(points.count),
      level_(points.level),
      uniform_srgba_(points.uniform_srgba),
      uniform_material_(points.uniform_material),
      surface_offsets_(points.surface_offsets) {
  GLint max_texels = 0;
  glGetIntegerv(GL_MAX_TEXTURE_BUFFER_SIZE, &max_texels);
  if (count_ > static_cast<std::uint64_t>(max_texels))
    throw Error(ErrorKind::environment, points.where + ": " + std::to_string(count_) +
                                            " points are more than this driver's buffer textures hold (" +
                                            std::to_string(max_texels) + "); draw a coarser level");
  textures_[0] = make_texture_buffer(GL_R32UI, points.surface.data(), points.surface.size() * 4, buffers_[0]);
  bytes_ = std::max<std::uint64_t>(points.surface.size() * 4, 4);
  if (!points.colour.empty()) {
    textures_[1] = make_texture_buffer(GL_R16UI, points.colour.data(), points.colour.size() * 2, buffers_[1]);
    bytes_ += points.colour.size() * 2;
  }
  if (!points.material.empty()) {
    material_bytes_ = materials_fit_bytes(points);
    if (material_bytes_) {
      const std::vector<std::uint8_t> bytes(points.material.begin(), points.material.end());
      textures_[2] = make_texture_buffer(GL_R8UI, bytes.data(), bytes.size(), buffers_[2]);
      bytes_ += bytes.size();
    } else {
      textures_[2] = make_texture_buffer(GL_R16UI, points.material.data(), points.material.size() * 2, buffers_[2]);
      bytes_ += points.material.size() * 2;
    }
  }
  if (!points.cells.empty()) {
    textures_[3] = make_texture_buffer(GL_RGBA16UI, points.cells.data(), points.cells.size() * 2, buffers_[3]);
    bytes_ += points.cells.size() * 2;
  }
  check_gl("point cloud upload");
}

GpuPointCloud::~GpuPointCloud() {
  glDeleteTextures(4, textures_);
  glDeleteBuffers(4, buffers_);
}

void GpuPointCloud::bind(const ShaderProgram& program, float surface_slab_cells) const {
  glBindTextureUnit(UNIT_POINT_SURFACE, textures_[0]);
  glBindTextureUnit(UNIT_POINT_COLOUR, textures_[1]);
  glBindTextureUnit(UNIT_POINT_MATERIAL, textures_[2]);
  glBindTextureUnit(UNIT_POINT_CELLS, textures_[3]);
  glUniform1i(program.uniform("points_coloured"), textures_[1] != 0);
  glUniform1i(program.uniform("points_with_materials"), textures_[2] != 0);
  const std::uint32_t c = uniform_srgba_;
  glUniform3f(program.uniform("points_uniform_srgb"), float(c & 0xFFu) / 255.0f, float((c >> 8) & 0xFFu) / 255.0f,
              float((c >> 16) & 0xFFu) / 255.0f);
  glUniform1ui(program.uniform("points_uniform_material"), uniform_material_);
  glUniform1f(program.uniform("cell_size"), static_cast<float>(2.0 / std::ldexp(1.0, static_cast<int>(level_))));
  glUniform1f(program.uniform("surface_offset_unit"), static_cast<float>(kSurfaceOffsetUnit));
  const bool slabs = surface_offsets_ && level_ >= kSurfaceSlabMinLevel;
  glUniform1f(program.uniform("surface_slab_cells"), slabs ? surface_slab_cells : 0.0f);
}

std::vector<GpuDecodedPoint> GpuPointCloud::download_decoded() const {
  std::vector<GpuDecodedPoint> out(count_);
  if (count_ == 0) return out;
  if (!has_cells()) throw Error(ErrorKind::usage, "GpuPointCloud::download_decoded needs the points' cells");
  GLuint decoded = 0;
  glCreateBuffers(1, &decoded);
  glNamedBufferStorage(decoded, static_cast<GLsizeiptr>(count_ * sizeof(GpuDecodedPoint)), nullptr, 0);
  const ShaderProgram decode({"points_decode.comp"});
  decode.use();
  bind(decode, 0.0f);
  glUniform1ui(decode.uniform("point_count"), static_cast<GLuint>(count_));
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_POINTS_DECODE_OUTPUT, decoded);
  glDispatchCompute(static_cast<GLuint>((count_ + 63) / 64), 1, 1);
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  glGetNamedBufferSubData(decoded, 0, static_cast<GLsizeiptr>(out.size() * sizeof(GpuDecodedPoint)), out.data());
  glDeleteBuffers(1, &decoded);
  check_gl("points_decode");
  return out;
}

}  // namespace vxp
