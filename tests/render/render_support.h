// Shared by the render tests: real packages converted from analytic meshes (and the Stanford Bunny), cached on
// disk per test binary build so that each test process does not convert again, and one-call rendering.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include <glm/mat4x4.hpp>

#include "tools/mesh_import/mesh_import.h"
#include "vxp/runtime/camera.h"
#include "vxp/runtime/mesh_object.h"
#include "vxp/runtime/renderer.h"

namespace vxp::test {

// The package of `soup` voxelized at `level` and converted with the default options (every stage), cached
// under the system temp folder by name, level and this binary's build time; or, with $VXP_TEST_PACKAGES set,
// NAME-LLEVEL.vxp in that folder, converted there if absent (the GPU bundle's gl-tests only read it, and check
// that it is this soup's package).
std::filesystem::path converted_package(const std::string& name, const TriangleSoup& soup, std::uint32_t level);

// The packages the instanced-scene tests share: an icosphere of radius 1 about the origin (its default level 7),
// and a torus (radii 0.8 and 0.25, level 7) whose enclosing proxy covers its hole, where rays that miss it must
// find what lies behind.
std::filesystem::path sphere_package(std::uint32_t level = 7);
std::filesystem::path torus_package();

// $VXP_TEST_PACKAGES/bunny.obj, else data/models/bunny.obj (scripts/fetch-model bunny), or nullopt when it has
// not been fetched.
std::optional<std::filesystem::path> bunny_obj();

// Small render settings for tests: `size` x `size`, the given mode, statistics on; the lookup back end of
// $VXP_TEST_LOOKUP (auto, sparse or paged) when it is set.
RenderSettings test_settings(int size, RenderMode mode, int lod = -1);

// Renders one frame of the package (and of `meshes`) and reads it back. Needs a current context.
FrameImages render_package(const std::filesystem::path& package, const RenderSettings& settings, const Camera& camera,
                           const glm::dmat4& placement = glm::dmat4(1), FrameStats* stats = nullptr);
// One frame of `scene` by a new renderer, read back with its counters. Needs a current context.
struct RenderedFrame {
  FrameImages images;
  FrameStats stats;
};
RenderedFrame render_scene(const Scene& scene, const RenderSettings& settings, const Camera& camera);
// Renders the triangles alone (the `mesh` reference).
FrameImages render_mesh(const MeshData& mesh, const RenderSettings& settings, const Camera& camera,
                        const glm::dmat4& placement = glm::dmat4(1));

// A camera around the package's source bounds (see orbit_camera).
Camera orbit_around(const std::filesystem::path& package, double yaw, double pitch, double distance_radii = 0,
                    const glm::dmat4& placement = glm::dmat4(1));
// The world size of a cell of `level` of the package.
double cell_size(const std::filesystem::path& package, std::uint32_t level);

// Scene building for the instanced-scene tests: a translation with a uniform scale, an instance of `object`, and a
// camera at `eye` looking at `target` (the other camera settings left at their defaults).
glm::dmat4 at(double x, double y, double z, double scale = 1);
VoxelInstance instance_of(VoxelObject& object, const glm::dmat4& transform, std::uint32_t id,
                          glm::vec3 tint = glm::vec3(1));
Camera looking_at(glm::dvec3 eye, glm::dvec3 target);

}  // namespace vxp::test
