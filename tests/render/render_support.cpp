#include "render_support.h"

#include <unistd.h>

#include <cstdlib>
#include <functional>
#include <utility>

#include <glm/gtc/matrix_transform.hpp>

#include "tests/voxelize/analytic_meshes.h"
#include "tools/svo/package_stages.h"
#include "tools/voxelize/voxelize.h"
#include "vxp/formats/error.h"
#include "vxp/formats/metadata.h"
#include "vxp/formats/package_reader.h"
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

// $VXP_TEST_PACKAGES: a folder of the packages the tests use, NAME-LLEVEL.vxp (scripts/gpu-bundle fills one by
// running these suites with it set, and carries it to a machine where they run without the pipeline).
const char* carried_packages() {
  const char* dir = std::getenv("VXP_TEST_PACKAGES");
  return dir && dir[0] ? dir : nullptr;
}

// A carried package must be the one this soup converts to: same finest level, same source bounds (the voxelizer's
// bounds of these very corners), so that a folder of another build's packages fails here and not in a comparison.
void expect_converted_from(const std::filesystem::path& path, const TriangleSoup& soup, std::uint32_t level) {
  const Metadata metadata = read_metadata(PackageReader(path));
  std::array<double, 3> lo{}, hi{};
  for (int a = 0; a < 3; ++a) lo[a] = hi[a] = soup.corners.at(0)[a];
  for (const auto& c : soup.corners)
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], c[a]), hi[a] = std::max(hi[a], c[a]);
  const bool same = metadata.grid.finest_level == level && metadata.bounds_min == lo && metadata.bounds_max == hi;
  if (!same)
    throw Error(ErrorKind::bad_input, path.string() + ": not the package of this test's mesh at level " +
                                          std::to_string(level) + " ($VXP_TEST_PACKAGES holds another build's)");
}

// The per-build cache folder's path of `file` (the packages of earlier builds of this tree removed once).
std::filesystem::path cached_path(const std::string& file) {
  const auto root = std::filesystem::temp_directory_path() / "vxp-tests";
  const auto dir = root / (cache_prefix() + build_stamp());
  if (!std::filesystem::exists(dir)) {
    // Packages of earlier builds of this tree are stale: remove them once, when this build's folder is made.
    std::error_code ignored;
    for (const auto& entry : std::filesystem::directory_iterator(root, ignored))
      if (entry.path().filename().string().rfind(cache_prefix(), 0) == 0) std::filesystem::remove_all(entry, ignored);
  }
  std::filesystem::create_directories(dir);
  return dir / file;
}

}  // namespace

std::filesystem::path converted_package(const std::string& name, const TriangleSoup& soup, std::uint32_t level) {
  const std::string file = name + "-L" + std::to_string(level) + ".vxp";
  const char* carried = carried_packages();
  const auto path = carried ? std::filesystem::path(carried) / file : cached_path(file);
  if (std::filesystem::exists(path)) {
    if (carried) expect_converted_from(path, soup, level);
    return path;
  }
#ifdef VXP_TEST_CARRIED_PACKAGES_ONLY
  // The GPU bundle's build of these suites links no pipeline: every package must have been carried.
  throw Error(ErrorKind::environment, path.string() + ": no such package; this build of the tests reads packages " +
                                          "from $VXP_TEST_PACKAGES (scripts/gpu-bundle writes them)");
#else
  if (carried) std::filesystem::create_directories(carried);
  VoxelizeOptions options;
  options.level = level;
  const VoxelGridSet grids = voxelize(soup, options, name);
  // The writer renames a complete file into place, so a test process running beside this one sees either
  // no package or a whole one.
  ConvertOptions convert_options;
  convert_options.materials = grids.materials;
  write_converted_package(octree_of(grids), package_metadata(grids), convert_options, path);
  return path;
#endif
}

std::optional<std::filesystem::path> bunny_obj() {
  // Carried with the packages where the source tree is not there (the GPU bundle).
  if (const char* dir = carried_packages(); dir && std::filesystem::exists(std::filesystem::path(dir) / "bunny.obj"))
    return std::filesystem::path(dir) / "bunny.obj";
#ifdef VXP_TEST_CARRIED_PACKAGES_ONLY
  return std::nullopt;  // everything such a build reads comes from the carried folder
#else
  const std::filesystem::path path = std::filesystem::path(VXP_SOURCE_DIR) / "data/models/bunny.obj";
  if (!std::filesystem::exists(path)) return std::nullopt;
  return path;
#endif
}

RenderSettings test_settings(int size, RenderMode mode, int lod) {
  RenderSettings s;
  s.width = s.height = size;
  s.mode = mode;
  s.lod = lod;
  s.stats = true;
  // $VXP_TEST_LOOKUP (auto, sparse or paged) runs every test that starts from these settings on that lookup back
  // end (scripts/gpu-bundle's gpu-check runs the suites once with each on a GPU).
  if (const char* lookup = std::getenv("VXP_TEST_LOOKUP"); lookup && lookup[0]) s.lookup = parse_lookup_backend(lookup);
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
