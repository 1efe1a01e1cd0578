// A voxel object: one package placed in the world. It opens the package (mmap) and reads the metadata and
// the proxy; the points, lookup table and octree of a level are read and uploaded the first time a frame
// asks for that level, and only the sections that level needs.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <vector>

#include <glm/mat4x4.hpp>

#include "vxp/formats/materials.h"
#include "vxp/formats/metadata.h"
#include "vxp/formats/package_reader.h"
#include "vxp/runtime/camera.h"
#include "vxp/runtime/gpu_lookup_table.h"

namespace vxp {

class GpuPointCloud;
class GpuSvo;

// A proxy mesh on the GPU (vertex array with positions and indices, normalized object space), and its
// bounding box as a second, 12-triangle proxy: it encloses whatever the proxy encloses, so a pre-pass may draw
// it instead where the proxy would have more triangles than pixels (RenderSettings::box_proxy_pixels_per_triangle).
class GpuProxy {
 public:
  // The proxy of `section` (a proxy_mesh or level_proxy_mesh section of `reader`).
  GpuProxy(const PackageReader& reader, const SectionInfo& section);
  ~GpuProxy();
  GpuProxy(const GpuProxy&) = delete;
  GpuProxy& operator=(const GpuProxy&) = delete;
  // The proxy, or its bounding box; `count` instances of it in one draw (gl_InstanceID 0..count-1).
  void draw(bool box = false) const;
  void draw_instances(int count, bool box = false) const;
  std::uint32_t triangle_count() const { return triangles_; }
  std::uint64_t gpu_bytes() const { return bytes_; }

 private:
  unsigned vertex_array_ = 0, buffers_[2] = {};
  std::uint32_t triangles_ = 0;  // the proxy's; the box's 12 follow them in the index buffer
  std::uint64_t bytes_ = 0;
};

class VoxelObject {
 public:
  // `placement` maps the package's object (source mesh) coordinates to world coordinates. Throws
  // vxp::Error (bad_input) for a package that cannot be read or has no lod_points.
  explicit VoxelObject(const std::filesystem::path& package, const glm::dmat4& placement = glm::dmat4(1));
  ~VoxelObject();
  VoxelObject(const VoxelObject&) = delete;
  VoxelObject& operator=(const VoxelObject&) = delete;

  const PackageReader& reader() const { return reader_; }
  const Metadata& metadata() const { return metadata_; }
  // The package's materials section (read when the object is made: a damaged one is bad input), or empty: a
  // package without one is shaded with the renderer's plain model.
  const std::vector<MaterialParameters>& materials() const { return materials_; }
  // Normalized object space [-1,1]^3 -> world.
  const glm::dmat4& model() const { return model_; }
  // Of the source mesh's bounds (what a camera frames) and of the voxel grid (what culling tests), world.
  Sphere source_bounds() const;
  Sphere grid_bounds() const;
  // Edge of a cell of `level` in world units.
  double cell_size_world(std::uint32_t level) const;

  // Levels with lod_points, ascending.
  const std::vector<std::uint32_t>& levels() const { return levels_; }
  // What the table of contents says, without reading a section (a frame plans with these before any upload):
  // the points of a stored level, and the triangles of the proxy that serves a level (0 without a proxy).
  std::uint64_t point_count(std::uint32_t level) const;
  std::uint32_t proxy_triangle_count(std::uint32_t level, bool per_level) const;
  // The stored level nearest to `level` from below (or the coarsest); throws usage if none is at or below
  // `level` and `exact` is set.
  std::uint32_t stored_level(std::uint32_t level, bool exact) const;

  // GPU resources, uploaded on first use (needs the context current). Throw vxp::Error (bad_input) when
  // the package lacks the section.
  // The proxy that serves `level` (`per_level`: the level's own, else the nearest coarser level's, else the
  // whole object's, SPEC.md "proxy_mesh"; otherwise the whole object's proxy_mesh). Levels served by the same
  // section share one upload.
  const GpuProxy& proxy(std::uint32_t level, bool per_level);
  // `with_cells`: the points' cells too (the points mode, which draws them without a lookup).
  const GpuPointCloud& points(std::uint32_t level, bool with_cells = false);
  const GpuLookupTable& lookup(std::uint32_t level, LookupBackend backend);
  const GpuSvo& svo(std::uint32_t level);

  // Frees the GPU points of every level: the next frame reads and uploads them again (a streamed object).
  void drop_points();

  // For a streaming runtime (LevelStreamer): whether a level's points (and lookup table) are on the GPU,
  // handing it data decoded elsewhere, and freeing a level's points and lookup tables.
  bool has_points(std::uint32_t level) const { return points_.count(level) != 0; }
  bool has_lookup(std::uint32_t level, LookupBackend backend) const;
  void install_points(std::uint32_t level, std::unique_ptr<GpuPointCloud> points);
  void install_lookup(std::uint32_t level, LookupBackend backend, std::unique_ptr<GpuLookupTable> table);
  void evict_level(std::uint32_t level);

  // Bytes of GPU memory held now, by resource ("points", "lookup", "svo", "proxy").
  std::map<std::string, std::uint64_t> gpu_bytes() const;

 private:
  PackageReader reader_;
  Metadata metadata_;
  glm::dmat4 placement_;
  glm::dmat4 model_;
  std::vector<std::uint32_t> levels_;
  std::vector<MaterialParameters> materials_;
  const SectionInfo* proxy_section(std::uint32_t level, bool per_level) const;
  std::map<std::uint64_t, std::unique_ptr<GpuProxy>> proxies_;  // by section offset
  std::map<std::uint32_t, std::unique_ptr<GpuPointCloud>> points_;
  std::map<std::pair<std::uint32_t, LookupBackend>, std::unique_ptr<GpuLookupTable>> lookups_;
  std::map<std::uint32_t, std::unique_ptr<GpuSvo>> svos_;
};

}  // namespace vxp
