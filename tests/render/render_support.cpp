#include "render_support.h"

#include <unistd.h>

#include <functional>
#include <utility>

#include <glm/gtc/matrix_transform.hpp>

#include "tests/voxelize/analytic_meshes.h"
#include "tools/svo/package_stages.h"
#include "tools/voxelize/voxelize.h"
#include "vxp/runtime/voxel_object.h"

namespace vxp::test {

namespace {

// Packages from an earlier build of the tests may come from other code: key the cache by this binary (its
// path: the test binaries of one tree, render_tests and batching_tests, and other trees on one machine must not
// remove each other's packages, which their processes may be reading) and its build time.
std::string cache_prefix() {
  const auto exe = std::filesystem::read_symlink("/proc/self/exe");
  return "render-packages-" + std::to_string(std::hash<std::string>{}(exe.string())) + "-";
}
std::string build_stamp() {
  const auto exe = std::filesystem::read_symlink("/proc/self/exe");
  return std::to_string(std::filesystem::last_write_time(exe).time_since_epoch().count());
}

}  // namespace

std::filesystem::path converted_package(const std::string& name, const TriangleSoup& soup, std::uint32_t level) {
  const auto root = std::filesystem::temp_directory_path() / "vxp-tests";
  const auto dir = root / (cache_prefix() + build_stamp());
  if (!std::filesystem::exists(dir)) {
    // Packages of earlier builds of this tree are stale: remove them once, when this build's folder is made.
    std::error_code ignored;
    for (const auto& entry : std::filesystem::directory_iterator(root, ignored))
      if (entry.path().filename().string().rfind(cache_prefix(), 0) == 0) std::filesystem::remove_all(entry, ignored);
  }
  std::filesystem::create_directories(dir);
  const auto path = dir / (name + "-L" + std::to_string(level) + ".vxp");
  if (std::filesystem::exists(path)) return path;
  VoxelizeOptions options;
  options.level = level;
  const VoxelGridSet grids = voxelize(soup, options, name);
  // The writer renames a complete file into place, so a test process running beside this one sees either
  // no package or a whole one.
  write_converted_package(octree_of(grids), package_metadata(grids), {}, path);
  return path;
}

std::optional<std::filesystem::path> bunny_obj() {
  const std::filesystem::path path = std::filesystem::path(VXP_SOURCE_DIR) / "data/models/bunny.obj";
  if (!std::filesystem::exists(path)) return std::nullopt;
  return path;
}

RenderSettings test_settings(int size, RenderMode mode, int lod) {
  RenderSettings s;
  s.width = s.height = size;
  s.mode = mode;
  s.lod = lod;
  s.stats = true;
  return s;
}

std::filesystem::path sphere_package(std::uint32_t level) {
  return converted_package("icosphere-centred", icosphere({0, 0, 0}, 1.0, 5), level);
}

std::filesystem::path torus_package() { return converted_package("torus-batching", torus(0.8, 0.25, 48, 16), 7); }

RenderedFrame render_scene(const Scene& scene, const RenderSettings& settings, const Camera& camera) {
  Renderer renderer(settings);
  RenderedFrame f;
  f.stats = renderer.render(scene, camera);
  f.images = renderer.read_back();
  return f;
}

FrameImages render_package(const std::filesystem::path& package, const RenderSettings& settings, const Camera& camera,
                           const glm::dmat4& placement, FrameStats* stats) {
  VoxelObject object(package, placement);
  Scene scene;
  scene.voxels.push_back(&object);
  RenderedFrame frame = render_scene(scene, settings, camera);
  if (stats) *stats = frame.stats;
  return std::move(frame.images);
}

FrameImages render_mesh(const MeshData& mesh, const RenderSettings& settings, const Camera& camera,
                        const glm::dmat4& placement) {
  MeshObject object(mesh, placement);
  RenderSettings s = settings;
  s.mode = RenderMode::mesh;
  Renderer renderer(s);
  Scene scene;
  scene.meshes.push_back(&object);
  renderer.render(scene, camera);
  return renderer.read_back();
}

Camera orbit_around(const std::filesystem::path& package, double yaw, double pitch, double distance_radii,
                    const glm::dmat4& placement) {
  const VoxelObject object(package, placement);
  return orbit_camera(object.source_bounds(), yaw, pitch, distance_radii);
}

double cell_size(const std::filesystem::path& package, std::uint32_t level) {
  return VoxelObject(package).cell_size_world(level);
}

glm::dmat4 at(double x, double y, double z, double scale) {
  return glm::scale(glm::translate(glm::dmat4(1), {x, y, z}), glm::dvec3(scale));
}

VoxelInstance instance_of(VoxelObject& object, const glm::dmat4& transform, std::uint32_t id, glm::vec3 tint) {
  VoxelInstance v(&object);
  v.transform = transform;
  v.id = id;
  v.tint = tint;
  return v;
}

Camera looking_at(glm::dvec3 eye, glm::dvec3 target) {
  Camera c;
  c.eye = eye;
  c.target = target;
  return c;
}

}  // namespace vxp::test
