#include "vxp/runtime/voxel_object.h"

#include "vxp/formats/materials.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <glm/gtc/matrix_transform.hpp>

#include "vxp/formats/error.h"
#include "vxp/formats/proxy_mesh.h"
#include "vxp/runtime/gl_check.h"
#include "vxp/runtime/gpu_point_cloud.h"
#include "vxp/runtime/gpu_svo.h"

namespace vxp {

namespace {
constexpr std::uint32_t kBoxTriangles = 12;

// The bounding box of `mesh`'s vertices as 8 vertices and 12 triangles appended to it, counter-clockwise seen
// from outside like the proxy's own.
void append_bounding_box(ProxyMesh& mesh) {
  std::array<float, 3> lo{1, 1, 1}, hi{-1, -1, -1};
  for (const auto& p : mesh.positions)
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], p[a]);
      hi[a] = std::max(hi[a], p[a]);
    }
  if (mesh.positions.empty()) lo = hi = {0, 0, 0};
  const auto base = static_cast<std::uint32_t>(mesh.positions.size());
  for (int i = 0; i < 8; ++i)
    mesh.positions.push_back({i & 1 ? hi[0] : lo[0], i & 2 ? hi[1] : lo[1], i & 4 ? hi[2] : lo[2]});
  // Corner i has x = bit 0, y = bit 1, z = bit 2; two triangles a face, wound outwards.
  const std::uint32_t faces[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                                     {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (const auto& f : faces) {
    mesh.triangles.push_back({base + f[0], base + f[1], base + f[2]});
    mesh.triangles.push_back({base + f[0], base + f[2], base + f[3]});
  }
}
}  // namespace

GpuProxy::GpuProxy(const PackageReader& reader, const SectionInfo& section) {
  ProxyMesh mesh = decode_proxy_mesh(reader.read(section), reader.where(section));
  if (mesh.triangles.size() != section.item_count)
    throw Error(ErrorKind::bad_input, reader.where(section) + ": holds " + std::to_string(mesh.triangles.size()) +
                                          " triangles, the table of contents says " +
                                          std::to_string(section.item_count));
  triangles_ = static_cast<std::uint32_t>(mesh.triangles.size());
  append_bounding_box(mesh);
  glCreateVertexArrays(1, &vertex_array_);
  glCreateBuffers(2, buffers_);
  const std::size_t vertex_bytes = mesh.positions.size() * 12, index_bytes = mesh.triangles.size() * 12;
  glNamedBufferStorage(buffers_[0], vertex_bytes, mesh.positions.data(), 0);
  glNamedBufferStorage(buffers_[1], index_bytes, mesh.triangles.data(), 0);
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

void GpuProxy::draw(bool box) const { draw_instances(1, box); }

void GpuProxy::draw_instances(int count, bool box) const {
  glBindVertexArray(vertex_array_);
  const std::uint32_t first = box ? triangles_ : 0, triangles = box ? kBoxTriangles : triangles_;
  glDrawElementsInstanced(GL_TRIANGLES, static_cast<GLsizei>(triangles * 3), GL_UNSIGNED_INT,
                          reinterpret_cast<const void*>(std::uintptr_t(first) * 12), count);
}

VoxelObject::VoxelObject(const std::filesystem::path& package, const glm::dmat4& placement)
    : reader_(package), metadata_(read_metadata(reader_)), placement_(placement) {
  levels_ = reader_.levels(pkg::SectionKind::lod_points);
  materials_ = read_materials(reader_).value_or(std::vector<MaterialParameters>{});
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

std::uint64_t VoxelObject::point_count(std::uint32_t level) const {
  const SectionInfo* section = reader_.find(pkg::SectionKind::lod_points, level);
  return section ? section->item_count : 0;
}

const SectionInfo* VoxelObject::proxy_section(std::uint32_t level, bool per_level) const {
  return per_level ? proxy_section_for_level(reader_, level) : reader_.find(pkg::SectionKind::proxy_mesh);
}

std::uint32_t VoxelObject::proxy_triangle_count(std::uint32_t level, bool per_level) const {
  const SectionInfo* section = proxy_section(level, per_level);
  return section ? static_cast<std::uint32_t>(section->item_count) : 0;
}

const GpuProxy& VoxelObject::proxy(std::uint32_t level, bool per_level) {
  const SectionInfo* section = proxy_section(level, per_level);
  if (!section)
    throw_bad_input(reader_.path(), "proxy_mesh", "the package has no proxy (run `vxp simplify-proxy` on it)");
  auto& slot = proxies_[section->offset];
  if (!slot) slot = std::make_unique<GpuProxy>(reader_, *section);
  return *slot;
}

const GpuPointCloud& VoxelObject::points(std::uint32_t level, bool with_cells) {
  auto& slot = points_[level];
  if (!slot || (with_cells && !slot->has_cells())) slot = std::make_unique<GpuPointCloud>(reader_, level, with_cells);
  return *slot;
}

const GpuLookupTable& VoxelObject::lookup(std::uint32_t level, LookupBackend backend) {
  auto& slot = lookups_[{level, resolved_backend(backend)}];
  if (!slot) slot = std::make_unique<GpuLookupTable>(reader_, level, backend);
  return *slot;
}

bool VoxelObject::has_lookup(std::uint32_t level, LookupBackend backend) const {
  return lookups_.count({level, resolved_backend(backend)}) != 0;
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
  lookups_[{level, resolved_backend(backend)}] = std::move(table);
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
  for (const auto& [offset, proxy] : proxies_) bytes["proxy"] += proxy->gpu_bytes();
  return bytes;
}

}  // namespace vxp
