// libFuzzer target: the scene file parser (docs/SCENES.md). Any text must give a description or a vxp::Error
// (bad_input naming the location), never another exception, a crash or a hang.
#include <cstdint>
#include <string>

#include "fuzz_support.h"
#include "tools/render/scene_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  vxp::fuzz::expect_only_vxp_errors("fuzz_scene_file", [&] {
    const vxp::SceneDescription scene = vxp::parse_scene(text, "/fuzz/scene.json");
    // What a renderer asks of a description: every frame's placements and camera.
    for (int frame : {0, 1, scene.path_frames / 2, scene.path_frames}) {
      for (const auto& instance : scene.instances) (void)instance.placement.at_frame(frame);
      (void)scene.camera_at(frame);
    }
  });
  return 0;
}
