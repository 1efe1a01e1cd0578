#include "vxp/runtime/voxel_object.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <glm/gtc/matrix_transform.hpp>

#include "vxp/formats/error.h"
#include "vxp/formats/proxy_mesh.h"
#include "vxp/runtime/gl_check.h"
#include "vxp/runtime/gpu_point_cloud.h"
#include "vxp/runtime/gpu_svo.h"

namespace vxp {

GpuProxy::GpuProxy(const PackageReader& reader) {
  const SectionInfo* section = reader.find(pkg::SectionKind::proxy_mesh);
  if (!section)
    throw_bad_input(reader.path(), "proxy_mesh", "the package has no proxy (run `vxp simplify-proxy` on it)");
  const ProxyMesh mesh = decode_proxy_mesh(reader.read(*section), reader.where(*section));
  triangles_ = static_cast<std::uint32_t>(mesh.triangles.size());
  glCreateVertexArrays(1, &vertex_array_);
  glCreateBuffers(2, buffers_);
  const std::size_t vertex_bytes = std::max<std::size_t>(mesh.positions.size() * 12, 12);
  const std::size_t index_bytes = std::max<std::size_t>(mesh.triangles.size() * 12, 12);
  glNamedBufferStorage(buffers_[0], vertex_bytes, mesh.positions.empty() ? nullptr : mesh.positions.data(), 0);
  glNamedBufferStorage(buffers_[1], index_bytes, mesh.triangles.empty() ? nullptr : mesh.triangles.data(), 0);
  glVertexArrayVertexBuffer(vertex_array_, 0, buffers_[0], 0, 12);
  glVertexArrayAttribFormat(vertex_array_, 0, 3, GL_FLOAT, GL_FALSE, 0);
  glVertexArrayAttribBinding(vertex_array_, 0, 0);
  glEnableVertexArrayAttrib(vertex_array_, 0);
  glVertexArrayElementBuffer(vertex_array_, buffers_[1]);
  check_gl("proxy upload");
  bytes_ = vertex_bytes + index_bytes;
}

GpuProxy::~GpuProxy() {
  glDeleteBuffers(2, buffers_);
  glDeleteVertexArrays(1, &vertex_array_);
}

void GpuProxy::draw() const {
  glBindVertexArray(vertex_array_);
  glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(triangles_ * 3), GL_UNSIGNED_INT, nullptr);
}

void GpuProxy::draw_instances(int count) const {
  glBindVertexArray(vertex_array_);
  glDrawElementsInstanced(GL_TRIANGLES, static_cast<GLsizei>(triangles_ * 3), GL_UNSIGNED_INT, nullptr, count);
}

VoxelObject::VoxelObject(const std::filesystem::path& package, const glm::dmat4& placement)
    : reader_(package), metadata_(read_metadata(reader_)), placement_(placement) {
  levels_ = reader_.levels(pkg::SectionKind::lod_points);
  if (levels_.empty()) throw_bad_input(package, "lod_points", "the package has no voxel points (run `vxp convert`)");
  const GridTransform& grid = metadata_.grid;
  // Normalized n in [-1,1] -> voxel v = (n + 1) 2^L / 2 -> object p = origin + v * voxel_size.
  const double half_extent = std::ldexp(grid.voxel_size, static_cast<int>(grid.finest_level)) / 2;
  const glm::dvec3 centre = glm::dvec3(grid.origin[0], grid.origin[1], grid.origin[2]) + half_extent;
  model_ = placement_ * glm::scale(glm::translate(glm::dmat4(1), centre), glm::dvec3(half_extent));
}

VoxelObject::~VoxelObject() = default;

Sphere VoxelObject::source_bounds() const {
  const glm::dvec3 lo(metadata_.bounds_min[0], metadata_.bounds_min[1], metadata_.bounds_min[2]);
  const glm::dvec3 hi(metadata_.bounds_max[0], metadata_.bounds_max[1], metadata_.bounds_max[2]);
  const glm::dvec3 c = glm::dvec3(placement_ * glm::dvec4((lo + hi) / 2.0, 1));
  const glm::dvec3 corner = glm::dvec3(placement_ * glm::dvec4(hi, 1));
  return {c, std::max(glm::length(corner - c), 1e-12)};
}

Sphere VoxelObject::grid_bounds() const {
  const glm::dvec3 c = glm::dvec3(model_ * glm::dvec4(0, 0, 0, 1));
  return {c, glm::length(glm::dvec3(model_ * glm::dvec4(1, 1, 1, 1)) - c)};
}

double VoxelObject::cell_size_world(std::uint32_t level) const {
  const double normalized = 2.0 / std::ldexp(1.0, static_cast<int>(level));
  return normalized * glm::length(glm::dvec3(model_[0]));
}

std::uint32_t VoxelObject::stored_level(std::uint32_t level, bool exact) const {
  const auto it = std::upper_bound(levels_.begin(), levels_.end(), level);
  if (exact && (it == levels_.begin() || *(it - 1) != level)) {
    std::string have;
    for (auto l : levels_) have += (have.empty() ? "" : ", ") + std::to_string(l);
    throw Error(ErrorKind::usage, reader_.path().string() + ": no level " + std::to_string(level) +
                                      " (the package has levels " + have + ")");
  }
  return it == levels_.begin() ? levels_.front() : *(it - 1);
}

const GpuProxy& VoxelObject::proxy() {
  if (!proxy_) proxy_ = std::make_unique<GpuProxy>(reader_);
  return *proxy_;
}

const GpuPointCloud& VoxelObject::points(std::uint32_t level) {
  auto& slot = points_[level];
  if (!slot) slot = std::make_unique<GpuPointCloud>(reader_, level);
  return *slot;
}

const GpuLookupTable& VoxelObject::lookup(std::uint32_t level, LookupBackend backend) {
  auto& slot = lookups_[{level, backend}];
  if (!slot) slot = std::make_unique<GpuLookupTable>(reader_, level, backend);
  return *slot;
}

const GpuSvo& VoxelObject::svo(std::uint32_t level) {
  auto& slot = svos_[level];
  if (!slot) slot = std::make_unique<GpuSvo>(reader_, level);
  return *slot;
}

void VoxelObject::drop_points() { points_.clear(); }

void VoxelObject::install_points(std::uint32_t level, std::unique_ptr<GpuPointCloud> points) {
  points_[level] = std::move(points);
}

void VoxelObject::install_lookup(std::uint32_t level, LookupBackend backend, std::unique_ptr<GpuLookupTable> table) {
  lookups_[{level, backend}] = std::move(table);
}

void VoxelObject::evict_level(std::uint32_t level) {
  points_.erase(level);
  for (auto it = lookups_.begin(); it != lookups_.end();)
    it = it->first.first == level ? lookups_.erase(it) : std::next(it);
}

std::map<std::string, std::uint64_t> VoxelObject::gpu_bytes() const {
  std::map<std::string, std::uint64_t> bytes{{"points", 0}, {"lookup", 0}, {"svo", 0}, {"proxy", 0}};
  for (const auto& [level, cloud] : points_) bytes["points"] += cloud->gpu_bytes();
  for (const auto& [key, table] : lookups_) bytes["lookup"] += table->gpu_bytes();
  for (const auto& [level, svo] : svos_) bytes["svo"] += svo->gpu_bytes();
  if (proxy_) bytes["proxy"] += proxy_->gpu_bytes();
  return bytes;
}

}  // namespace vxp
