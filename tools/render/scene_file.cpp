#include "tools/render/scene_file.h"

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <nlohmann/json.hpp>

#include "vxp/formats/error.h"
#include "vxp/runtime/renderer.h"

namespace vxp {

namespace {

using nlohmann::json;

// Reads one JSON value with its location for messages ("instances[3].translate").
class Reader {
 public:
  explicit Reader(const std::filesystem::path& file) : file_(file) {}

  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw_bad_input(file_, where, what);
  }

  const json& member(const json& object, const std::string& where, const char* key) const {
    if (!object.contains(key)) fail(where, std::string("missing \"") + key + "\"");
    return object.at(key);
  }

  double number(const json& v, const std::string& where) const {
    if (!v.is_number()) fail(where, "expected a number, got " + type_of(v));
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail(where, "expected a finite number");
    return d;
  }

  glm::dvec3 vec3(const json& v, const std::string& where) const {
    if (!v.is_array() || v.size() != 3) fail(where, "expected an array of 3 numbers");
    return {number(v[0], where + "[0]"), number(v[1], where + "[1]"), number(v[2], where + "[2]")};
  }

  std::string string(const json& v, const std::string& where) const {
    if (!v.is_string()) fail(where, "expected a string, got " + type_of(v));
    return v.get<std::string>();
  }

  bool boolean(const json& v, const std::string& where) const {
    if (!v.is_boolean()) fail(where, "expected true or false, got " + type_of(v));
    return v.get<bool>();
  }

  // Every key of `object` must be one of `known`: a misspelt key is an error, not silently ignored.
  void only(const json& object, const std::string& where, std::initializer_list<const char*> known) const {
    if (!object.is_object()) fail(where, "expected an object, got " + type_of(object));
    for (const auto& [key, value] : object.items()) {
      bool found = false;
      for (const char* k : known) found |= key == k;
      if (!found) {
        std::string list;
        for (const char* k : known) list += std::string(list.empty() ? "" : ", ") + k;
        fail(where, "unknown key \"" + key + "\" (expected " + list + ")");
      }
    }
  }

  static std::string type_of(const json& v) { return v.type_name(); }

  const std::filesystem::path& file() const { return file_; }

 private:
  std::filesystem::path file_;
};

std::filesystem::path resolve(const std::filesystem::path& scene_file, const std::string& path) {
  const std::filesystem::path p(path);
  return p.is_absolute() ? p : scene_file.parent_path() / p;
}

// Named entries of "packages" or "meshes": {"name": "file"} or {"name": {"path": "file", ...}}.
template <typename Entry, typename Extra>
std::vector<Entry> read_named(const Reader& r, const json& root, const char* key, Extra extra) {
  std::vector<Entry> entries;
  if (!root.contains(key)) return entries;
  const json& all = root.at(key);
  if (!all.is_object()) r.fail(key, "expected an object of name: path");
  for (const auto& [name, value] : all.items()) {
    const std::string where = std::string(key) + "." + name;
    Entry e;
    e.name = name;
    if (value.is_string()) {
      e.path = resolve(r.file(), value.template get<std::string>());
    } else {
      extra(e, value, where);
      e.path = resolve(r.file(), r.string(r.member(value, where, "path"), where + ".path"));
    }
    entries.push_back(e);
  }
  return entries;
}

ScenePlacement read_placement(const Reader& r, const json& v, const std::string& where) {
  ScenePlacement p;
  if (v.contains("matrix")) {
    const json& m = v.at("matrix");
    if (!m.is_array() || m.size() != 16) r.fail(where + ".matrix", "expected 16 numbers (column-major)");
    glm::dmat4 matrix;
    for (int i = 0; i < 16; ++i)
      glm::value_ptr(matrix)[i] = r.number(m[i], where + ".matrix[" + std::to_string(i) + "]");
    if (!(std::abs(glm::determinant(glm::dmat3(matrix))) > 1e-300))
      r.fail(where + ".matrix", "the matrix is singular (a zero scale flattens the object)");
    if (v.contains("translate") || v.contains("rotate") || v.contains("scale"))
      r.fail(where, "give either \"matrix\" or translate/rotate/scale, not both");
    p.matrix = matrix;
  }
  if (v.contains("translate")) p.translate = r.vec3(v.at("translate"), where + ".translate");
  if (v.contains("rotate")) p.rotate_degrees = r.vec3(v.at("rotate"), where + ".rotate");
  if (v.contains("scale")) {
    const json& s = v.at("scale");
    p.scale = s.is_array() ? r.vec3(s, where + ".scale") : glm::dvec3(r.number(s, where + ".scale"));
    if (p.scale.x == 0 || p.scale.y == 0 || p.scale.z == 0)
      r.fail(where + ".scale", "a scale of 0 flattens the object");
  }
  if (v.contains("velocity")) p.velocity = r.vec3(v.at("velocity"), where + ".velocity");
  if (v.contains("spin")) {
    const json& s = v.at("spin");
    const std::string w = where + ".spin";
    r.only(s, w, {"axis", "degrees_per_frame", "centre"});
    if (s.contains("axis")) p.spin_axis = r.vec3(s.at("axis"), w + ".axis");
    if (glm::length(p.spin_axis) == 0) r.fail(w + ".axis", "the axis must not be zero");
    p.spin_axis = glm::normalize(p.spin_axis);
    p.spin_degrees_per_frame = r.number(r.member(s, w, "degrees_per_frame"), w + ".degrees_per_frame");
    if (s.contains("centre")) p.spin_centre = r.vec3(s.at("centre"), w + ".centre");
  }
  return p;
}

Camera read_camera(const Reader& r, const json& v, const std::string& where) {
  r.only(v, where, {"eye", "target", "up", "fov"});
  Camera c;
  c.eye = r.vec3(r.member(v, where, "eye"), where + ".eye");
  c.target = r.vec3(r.member(v, where, "target"), where + ".target");
  if (v.contains("up")) c.up = r.vec3(v.at("up"), where + ".up");
  if (v.contains("fov")) c.fov_y_degrees = r.number(v.at("fov"), where + ".fov");
  if (!(c.fov_y_degrees > 0 && c.fov_y_degrees < 180)) r.fail(where + ".fov", "expected degrees in (0, 180)");
  const glm::dvec3 forward = c.target - c.eye;
  if (glm::length(forward) == 0) r.fail(where, "eye and target are the same point");
  if (glm::length(glm::cross(forward, c.up)) <= 1e-12 * glm::length(forward) * glm::length(c.up))
    r.fail(where + ".up", "up is zero or parallel to the view direction");
  return c;
}

std::size_t index_of(const Reader& r, const std::map<std::string, std::size_t>& names, const std::string& name,
                     const std::string& where, const char* what) {
  const auto it = names.find(name);
  if (it == names.end()) {
    std::string list;
    for (const auto& [n, i] : names) list += (list.empty() ? "" : ", ") + n;
    r.fail(where, "'" + name + "' is not one of the " + what + " (" + (list.empty() ? "none" : list) + ")");
  }
  return it->second;
}

}  // namespace

glm::dmat4 ScenePlacement::at_frame(double frame) const {
  glm::dmat4 base;
  if (matrix) {
    base = glm::translate(glm::dmat4(1), velocity * frame) * *matrix;
  } else {
    base = glm::translate(glm::dmat4(1), translate + velocity * frame);
    base = glm::rotate(base, glm::radians(rotate_degrees.z), glm::dvec3(0, 0, 1));
    base = glm::rotate(base, glm::radians(rotate_degrees.y), glm::dvec3(0, 1, 0));
    base = glm::rotate(base, glm::radians(rotate_degrees.x), glm::dvec3(1, 0, 0));
  }
  if (spin_degrees_per_frame != 0) {
    base = glm::translate(base, spin_centre);
    base = glm::rotate(base, glm::radians(spin_degrees_per_frame * frame), spin_axis);
    base = glm::translate(base, -spin_centre);
  }
  return matrix ? base : glm::scale(base, scale);
}

bool SceneDescription::dynamic() const {
  for (const SceneInstance& i : instances)
    if (i.placement.dynamic()) return true;
  for (const SceneMeshInstance& i : mesh_instances)
    if (i.placement.dynamic()) return true;
  for (const ScenePackage& p : packages)
    if (p.streamed) return true;
  return false;
}

std::optional<Camera> SceneDescription::camera_at(int frame) const {
  if (camera_path.size() < 2 || path_frames < 2) return camera_path.size() == 1 ? camera_path[0] : camera;
  const double along = double(std::clamp(frame, 0, path_frames - 1)) / (path_frames - 1) * (camera_path.size() - 1);
  const std::size_t k = std::min(static_cast<std::size_t>(along), camera_path.size() - 2);
  const double u = along - k;
  const Camera& a = camera_path[k];
  const Camera& b = camera_path[k + 1];
  Camera c;
  c.eye = glm::mix(a.eye, b.eye, u);
  c.target = glm::mix(a.target, b.target, u);
  c.up = glm::mix(a.up, b.up, u);
  c.fov_y_degrees = a.fov_y_degrees + (b.fov_y_degrees - a.fov_y_degrees) * u;
  return c;
}

SceneDescription parse_scene(const std::string& text, const std::filesystem::path& file) {
  const Reader r(file);
  json root;
  try {
    root = json::parse(text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for a number beyond a double
    r.fail("", std::string("not valid JSON: ") + e.what());
  }
  r.only(
      root, "the top level",
      {"vxp_scene", "packages", "meshes", "instances", "mesh_instances", "lights", "ambient", "camera", "camera_path"});
  const json& version = r.member(root, "the top level", "vxp_scene");
  if (!version.is_number_integer() || version.get<long long>() != 1)
    r.fail("vxp_scene", "expected 1 (the only scene file version), got " + version.dump());

  SceneDescription scene;
  scene.file = file;
  scene.packages =
      read_named<ScenePackage>(r, root, "packages", [&](ScenePackage& p, const json& v, const std::string& w) {
        r.only(v, w, {"path", "streamed"});
        if (v.contains("streamed")) p.streamed = r.boolean(v.at("streamed"), w + ".streamed");
      });
  scene.meshes = read_named<SceneMesh>(
      r, root, "meshes", [&](SceneMesh&, const json& v, const std::string& w) { r.only(v, w, {"path"}); });
  std::map<std::string, std::size_t> package_names, mesh_names;
  for (std::size_t i = 0; i < scene.packages.size(); ++i) package_names[scene.packages[i].name] = i;
  for (std::size_t i = 0; i < scene.meshes.size(); ++i) mesh_names[scene.meshes[i].name] = i;

  const char* placement_keys[] = {"translate", "rotate", "scale", "matrix", "velocity", "spin"};
  if (root.contains("instances")) {
    const json& all = root.at("instances");
    if (!all.is_array()) r.fail("instances", "expected an array");
    for (std::size_t i = 0; i < all.size(); ++i) {
      const std::string where = "instances[" + std::to_string(i) + "]";
      const json& v = all[i];
      r.only(v, where,
             {"package", "id", "tint", placement_keys[0], placement_keys[1], placement_keys[2], placement_keys[3],
              placement_keys[4], placement_keys[5]});
      SceneInstance instance;
      instance.package = index_of(r, package_names, r.string(r.member(v, where, "package"), where + ".package"),
                                  where + ".package", "packages");
      instance.id = static_cast<std::uint32_t>(i);
      if (v.contains("id")) {
        const json& id = v.at("id");
        if (!id.is_number_unsigned() || id.get<unsigned long long>() >= 0x80000000ull)
          r.fail(where + ".id", "expected an integer 0 .. 2^31-1 (ids from 2^31 up name the meshes)");
        instance.id = static_cast<std::uint32_t>(id.get<unsigned long long>());
      }
      if (v.contains("tint")) {
        const glm::dvec3 tint = r.vec3(v.at("tint"), where + ".tint");
        if (glm::any(glm::lessThan(tint, glm::dvec3(0)))) r.fail(where + ".tint", "expected linear RGB >= 0");
        instance.tint = glm::vec3(tint);
      }
      instance.placement = read_placement(r, v, where);
      scene.instances.push_back(instance);
    }
  }
  if (root.contains("mesh_instances")) {
    const json& all = root.at("mesh_instances");
    if (!all.is_array()) r.fail("mesh_instances", "expected an array");
    for (std::size_t i = 0; i < all.size(); ++i) {
      const std::string where = "mesh_instances[" + std::to_string(i) + "]";
      const json& v = all[i];
      r.only(v, where,
             {"mesh", placement_keys[0], placement_keys[1], placement_keys[2], placement_keys[3], placement_keys[4],
              placement_keys[5]});
      SceneMeshInstance instance;
      instance.mesh =
          index_of(r, mesh_names, r.string(r.member(v, where, "mesh"), where + ".mesh"), where + ".mesh", "meshes");
      instance.placement = read_placement(r, v, where);
      scene.mesh_instances.push_back(instance);
    }
  }
  if (root.contains("lights")) {
    const json& all = root.at("lights");
    if (!all.is_array()) r.fail("lights", "expected an array of directional lights");
    if (all.size() > kMaxLights)
      r.fail("lights",
             "at most " + std::to_string(kMaxLights) + " directional lights, got " + std::to_string(all.size()));
    for (std::size_t i = 0; i < all.size(); ++i) {
      const std::string where = "lights[" + std::to_string(i) + "]";
      r.only(all[i], where, {"direction", "colour"});
      SceneLight light;
      light.direction = r.vec3(r.member(all[i], where, "direction"), where + ".direction");
      if (glm::length(light.direction) == 0) r.fail(where + ".direction", "the direction must not be zero");
      light.direction = glm::normalize(light.direction);
      if (all[i].contains("colour")) {
        const glm::dvec3 c = r.vec3(all[i].at("colour"), where + ".colour");
        if (glm::any(glm::lessThan(c, glm::dvec3(0)))) r.fail(where + ".colour", "expected linear RGB >= 0");
        light.colour = glm::vec3(c);
      }
      scene.lights.push_back(light);
    }
  }
  if (root.contains("ambient")) {
    scene.ambient = static_cast<float>(r.number(root.at("ambient"), "ambient"));
    if (scene.ambient < 0 || scene.ambient > 1) r.fail("ambient", "expected 0 .. 1");
  }
  if (root.contains("camera")) scene.camera = read_camera(r, root.at("camera"), "camera");
  if (root.contains("camera_path")) {
    const json& path = root.at("camera_path");
    r.only(path, "camera_path", {"frames", "keys"});
    const json& frames = r.member(path, "camera_path", "frames");
    if (!frames.is_number_unsigned() || frames.get<unsigned long long>() < 1 ||
        frames.get<unsigned long long>() > 1000000)
      r.fail("camera_path.frames", "expected an integer 1 .. 1000000");
    scene.path_frames = static_cast<int>(frames.get<unsigned long long>());
    const json& keys = r.member(path, "camera_path", "keys");
    if (!keys.is_array() || keys.empty()) r.fail("camera_path.keys", "expected a non-empty array of cameras");
    for (std::size_t i = 0; i < keys.size(); ++i)
      scene.camera_path.push_back(read_camera(r, keys[i], "camera_path.keys[" + std::to_string(i) + "]"));
  }
  if (scene.instances.empty() && scene.mesh_instances.empty())
    r.fail("instances", "the scene has nothing to draw (no instances and no mesh_instances)");
  return scene;
}

SceneDescription read_scene_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw_environment(file, "cannot open the scene file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw_environment(file, "cannot read the scene file");
  return parse_scene(text.str(), file);
}

bool is_scene_file(const std::filesystem::path& path) { return path.extension() == ".json"; }

}  // namespace vxp
