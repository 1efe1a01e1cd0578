// The renderer's shader programs, each built the first time a pass asks for it (so a mode never compiles what it
// does not draw, and a pass builds its programs before its timer starts), kept for the renderer's lifetime.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "vxp/runtime/shader_program.h"

namespace vxp {

class ProgramCache {
 public:
  // The program linked from `stages` (e.g. {"fullscreen.vert", "smooth_normals.frag"}) with `defines`.
  const ShaderProgram& get(const std::vector<std::string>& stages, const std::vector<std::string>& defines = {});

 private:
  std::map<std::pair<std::vector<std::string>, std::vector<std::string>>, std::unique_ptr<ShaderProgram>> programs_;
};

}  // namespace vxp
