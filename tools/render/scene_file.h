// The scene file (docs/SCENES.md): packages, their instances, triangle meshes, lights, a camera and a camera
// path, as JSON. Parsing is pure data (no GL), so the parser can be tested and fuzzed on its own;
// scene_loader.h turns a description into the runtime's objects.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "vxp/runtime/camera.h"

namespace vxp {

struct ScenePackage {
  std::string name;
  std::filesystem::path path;  // resolved against the scene file's folder
  bool streamed = false;       // points re-uploaded every frame (the paper's Table 1 "streamed object")
};

struct SceneMesh {
  std::string name;
  std::filesystem::path path;
};

// How an instance moves from frame to frame: the transform of frame f is
//   translate(translate + velocity f) * rotate(rotate) * spin(spin_degrees_per_frame f about spin_axis
//   through spin_centre) * scale(scale)
struct ScenePlacement {
  glm::dvec3 translate{0};
  glm::dvec3 rotate_degrees{0};  // about X, then Y, then Z (applied in that order)
  glm::dvec3 scale{1};
  std::optional<glm::dmat4> matrix;  // instead of translate/rotate/scale (column-major, 16 numbers)
  glm::dvec3 velocity{0};            // world units per frame
  glm::dvec3 spin_axis{0, 1, 0};
  double spin_degrees_per_frame = 0;
  glm::dvec3 spin_centre{0};  // in the object's own coordinates
  bool dynamic() const { return velocity != glm::dvec3(0) || spin_degrees_per_frame != 0; }
  glm::dmat4 at_frame(double frame) const;
};

struct SceneInstance {
  std::size_t package = 0;  // index into SceneDescription::packages
  std::uint32_t id = 0;
  glm::vec3 tint{1.0f};
  ScenePlacement placement;
};

struct SceneMeshInstance {
  std::size_t mesh = 0;  // index into SceneDescription::meshes
  ScenePlacement placement;
};

struct SceneLight {
  glm::dvec3 direction{-0.4, 0.6, 0.7};  // world space, towards the light
  glm::vec3 colour{1.0f};                // linear
};

struct SceneDescription {
  std::filesystem::path file;
  std::vector<ScenePackage> packages;
  std::vector<SceneMesh> meshes;
  std::vector<SceneInstance> instances;
  std::vector<SceneMeshInstance> mesh_instances;
  std::vector<SceneLight> lights;  // at most kMaxLights (renderer.h); empty: the renderer's default light
  float ambient = 0.2f;
  std::optional<Camera> camera;
  std::vector<Camera> camera_path;  // keys, passed through at equal steps by frames 0 .. path_frames - 1
  int path_frames = 0;
  bool dynamic() const;  // any instance moves or any package is streamed
  // The camera of `frame`: on the path when there is one (linear between keys), else `camera`.
  std::optional<Camera> camera_at(int frame) const;
};

// Throws vxp::Error (bad_input) naming the file, the JSON location ("instances[3].package") and what was
// expected; or environment when the file cannot be read.
SceneDescription read_scene_file(const std::filesystem::path& file);
// The same from text in memory (`file` names it in errors and resolves relative paths).
SceneDescription parse_scene(const std::string& text, const std::filesystem::path& file);

// True when `path` names a scene file rather than a package (by its .json extension).
bool is_scene_file(const std::filesystem::path& path);

}  // namespace vxp
