// The scene file parser (docs/SCENES.md) without GL: what a valid file means, and a clear error naming the
// file and the JSON location for each kind of bad input.
#include <gtest/gtest.h>

#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "tools/render/scene_file.h"
#include "vxp/formats/error.h"

using namespace vxp;

namespace {

const std::filesystem::path kFile = "/scenes/demo.json";

std::string with(const std::string& instances, const std::string& extra = "") {
  return R"({"vxp_scene": 1, "packages": {"bunny": "models/bunny.vxp", "dragon": {"path": "/abs/dragon.vxp", "streamed": true}},
             "instances": )" +
         instances + extra + "}";
}

// The message of the bad_input error parse_scene throws for `text`.
std::string error_of(const std::string& text) {
  try {
    parse_scene(text, kFile);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::bad_input) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no error for " << text;
  return "";
}

void expect_error(const std::string& text, const std::string& where, const std::string& what) {
  const std::string message = error_of(text);
  EXPECT_NE(message.find(kFile.string()), std::string::npos) << message;
  EXPECT_NE(message.find(where), std::string::npos) << "expected '" << where << "' in: " << message;
  EXPECT_NE(message.find(what), std::string::npos) << "expected '" << what << "' in: " << message;
}

glm::dvec3 apply(const glm::dmat4& m, glm::dvec3 p) { return glm::dvec3(m * glm::dvec4(p, 1)); }

}  // namespace

TEST(SceneFile, ReadsPackagesInstancesLightsAndCameras) {
  const SceneDescription s =
      parse_scene(with(R"([{"package": "bunny", "id": 5, "translate": [1, 2, 3], "scale": 2, "tint": [1, 0.5, 0.25]},
                {"package": "dragon", "rotate": [0, 90, 0]}])",
                       R"(, "lights": [{"direction": [0, 2, 0], "colour": [0.5, 0.5, 0.5]}], "ambient": 0.1,
              "camera": {"eye": [0, 0, 5], "target": [0, 0, 0], "fov": 30})"),
                  kFile);
  ASSERT_EQ(s.packages.size(), 2u);
  // Packages in name order (JSON objects are unordered): bunny, then dragon.
  EXPECT_EQ(s.packages[0].path, std::filesystem::path("/scenes/models/bunny.vxp"));
  EXPECT_FALSE(s.packages[0].streamed);
  EXPECT_EQ(s.packages[1].path, std::filesystem::path("/abs/dragon.vxp"));
  EXPECT_TRUE(s.packages[1].streamed);
  ASSERT_EQ(s.instances.size(), 2u);
  EXPECT_EQ(s.instances[0].id, 5u);
  EXPECT_EQ(s.instances[1].id, 1u) << "an instance without an id gets its index";
  EXPECT_EQ(s.instances[1].package, 1u);
  EXPECT_FLOAT_EQ(s.instances[0].tint.y, 0.5f);
  // translate * scale: (1,1,1) -> (3,4,5).
  const glm::dvec3 p = apply(s.instances[0].placement.at_frame(0), {1, 1, 1});
  EXPECT_NEAR(glm::length(p - glm::dvec3(3, 4, 5)), 0, 1e-12);
  // Rotating 90 degrees about Y takes +X to -Z.
  const glm::dvec3 q = apply(s.instances[1].placement.at_frame(0), {1, 0, 0});
  EXPECT_NEAR(glm::length(q - glm::dvec3(0, 0, -1)), 0, 1e-12);
  ASSERT_EQ(s.lights.size(), 1u);
  EXPECT_NEAR(s.lights[0].direction.y, 1.0, 1e-12) << "directions are normalized";
  EXPECT_FLOAT_EQ(s.ambient, 0.1f);
  ASSERT_TRUE(s.camera_at(0));
  EXPECT_DOUBLE_EQ(s.camera_at(0)->fov_y_degrees, 30);
  EXPECT_TRUE(s.dynamic()) << "a streamed package makes every frame different";
}

TEST(SceneFile, MovingInstancesAndCameraPathsFollowTheirFormulas) {
  const SceneDescription s =
      parse_scene(with(R"([{"package": "bunny", "translate": [10, 0, 0], "velocity": [0, 0, -0.5],
                 "spin": {"axis": [0, 1, 0], "degrees_per_frame": 30, "centre": [1, 0, 0]}}])",
                       R"(, "camera_path": {"frames": 5, "keys": [{"eye": [0, 0, 4], "target": [0, 0, 0]},
                                                     {"eye": [4, 0, 0], "target": [0, 0, 0]},
                                                     {"eye": [0, 4, 0.001], "target": [0, 0, 0], "fov": 60}]})"),
                  kFile);
  const ScenePlacement& p = s.instances[0].placement;
  EXPECT_TRUE(p.dynamic());
  // Frame 3: the spin turned 90 degrees about the vertical axis through (1,0,0); then translated by
  // (10, 0, -1.5). The spin centre stays put: (1,0,0) -> (11, 0, -1.5); (2,0,0) turns to (1,0,-1).
  EXPECT_NEAR(glm::length(apply(p.at_frame(3), {1, 0, 0}) - glm::dvec3(11, 0, -1.5)), 0, 1e-12);
  EXPECT_NEAR(glm::length(apply(p.at_frame(3), {2, 0, 0}) - glm::dvec3(11, 0, -2.5)), 0, 1e-12);
  // Five frames over three keys: frame 2 is the middle key, frame 1 halfway to it, the last frame the last key.
  EXPECT_NEAR(glm::length(s.camera_at(2)->eye - glm::dvec3(4, 0, 0)), 0, 1e-12);
  EXPECT_NEAR(glm::length(s.camera_at(1)->eye - glm::dvec3(2, 0, 2)), 0, 1e-12);
  EXPECT_DOUBLE_EQ(s.camera_at(3)->fov_y_degrees, 50);
  EXPECT_NEAR(glm::length(s.camera_at(4)->eye - glm::dvec3(0, 4, 0.001)), 0, 1e-12);
  EXPECT_NEAR(glm::length(s.camera_at(99)->eye - glm::dvec3(0, 4, 0.001)), 0, 1e-12) << "past the end: the last key";
}

TEST(SceneFile, BadFilesNameTheFileTheLocationAndWhatWasExpected) {
  expect_error("{\"vxp_scene\": 1, ", "", "not valid JSON");
  // Found by fuzz_scene_file: a number beyond a double is nlohmann's out_of_range, not a parse_error.
  expect_error(with("[]", R"(, "ambient": 1e999999999999)"), "", "not valid JSON");
  expect_error(R"({"vxp_scene": 2, "instances": []})", "vxp_scene", "expected 1");
  expect_error(R"({"instances": []})", "the top level", "missing \"vxp_scene\"");
  expect_error(with("[]", R"(, "lightz": [])"), "the top level", "unknown key \"lightz\"");
  expect_error(with("[]"), "instances", "nothing to draw");
  expect_error(with(R"([{"package": "bunyn"}])"), "instances[0].package",
               "'bunyn' is not one of the packages (bunny, dragon)");
  expect_error(with(R"([{"package": "bunny"}, {"package": 3}])"), "instances[1].package", "expected a string");
  expect_error(with(R"([{"package": "bunny", "translate": [1, 2]}])"), "instances[0].translate", "3 numbers");
  expect_error(with(R"([{"package": "bunny", "translate": [1, "x", 2]}])"), "instances[0].translate[1]",
               "expected a number");
  expect_error(with(R"([{"package": "bunny", "scale": 0}])"), "instances[0].scale", "flattens");
  expect_error(with(R"([{"package": "bunny", "matrix": [1, 0, 0]}])"), "instances[0].matrix", "16 numbers");
  expect_error(with(R"([{"package": "bunny", "matrix": [0,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]}])"), "instances[0].matrix",
               "singular");
  expect_error(with(R"([{"package": "bunny", "matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1], "scale": 2}])"),
               "instances[0]", "not both");
  expect_error(with(R"([{"package": "bunny", "id": -1}])"), "instances[0].id", "0 .. 2^31-1");
  expect_error(with(R"([{"package": "bunny", "id": 2147483648}])"), "instances[0].id", "0 .. 2^31-1");
  expect_error(with(R"([{"package": "bunny", "spin": {"axis": [0, 0, 0], "degrees_per_frame": 1}}])"),
               "instances[0].spin.axis", "must not be zero");
  expect_error(with(R"([{"package": "bunny", "spin": {"axis": [0, 1, 0]}}])"), "instances[0].spin",
               "missing \"degrees_per_frame\"");
  expect_error(with(R"([{"package": "bunny"}])", R"(, "lights": [{}, {}, {}, {}, {}])"), "lights", "at most 4");
  expect_error(with(R"([{"package": "bunny"}])", R"(, "lights": [{"direction": [0, 0, 0]}])"), "lights[0].direction",
               "must not be zero");
  expect_error(with(R"([{"package": "bunny"}])", R"(, "camera": {"eye": [0, 0, 1], "target": [0, 0, 1]})"), "camera",
               "the same point");
  expect_error(with(R"([{"package": "bunny"}])", R"(, "camera": {"eye": [0, 5, 0], "target": [0, 0, 0]})"), "camera.up",
               "parallel");
  expect_error(with(R"([{"package": "bunny"}])", R"(, "camera": {"eye": [0, 0, 5], "target": [0, 0, 0], "fov": 180})"),
               "camera.fov", "(0, 180)");
  expect_error(with(R"([{"package": "bunny"}])", R"(, "camera_path": {"frames": 0, "keys": []})"), "camera_path.frames",
               "1 .. 1000000");
  expect_error(with(R"([{"package": "bunny"}])", R"(, "ambient": 2)"), "ambient", "0 .. 1");
  expect_error(R"({"vxp_scene": 1, "meshes": {"floor": "floor.obj"}, "mesh_instances": [{"mesh": "flor"}]})",
               "mesh_instances[0].mesh", "'flor' is not one of the meshes (floor)");
}

TEST(SceneFile, AMissingFileIsAnEnvironmentErrorNamingIt) {
  try {
    read_scene_file("/nonexistent/scene.json");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::environment);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/scene.json"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(is_scene_file("a/b.json"));
  EXPECT_FALSE(is_scene_file("a/b.vxp"));
}
