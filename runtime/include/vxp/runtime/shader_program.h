// GLSL programs built from the shaders embedded at build time (shaders/ in the source tree). A line
// `#include "name.glsl"` in a shader is replaced by that embedded file, so shared helpers (the point
// record decoding, later the lookup function and the DDA) live in one place.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace vxp {

// The embedded text of shaders/<name>, with includes resolved. Throws vxp::Error (environment) if a
// file is not embedded (a build problem, not a user's).
std::string shader_source(std::string_view name);

class ShaderProgram {
 public:
  // Compiles and links the named stages, e.g. {"points_decode.comp"}; the stage is taken from the
  // extension (.vert .geom .frag .comp). Throws vxp::Error (environment) with the driver's log.
  // `defines` (e.g. {"LOOKUP_SPARSE"}) are #defined in every stage, right after its #version line.
  explicit ShaderProgram(const std::vector<std::string>& stage_files, const std::vector<std::string>& defines = {});
  ~ShaderProgram();
  ShaderProgram(ShaderProgram&& other) noexcept;
  ShaderProgram(const ShaderProgram&) = delete;
  ShaderProgram& operator=(const ShaderProgram&) = delete;

  unsigned id() const { return program_; }
  void use() const;
  // Uniform location; -1 (ignored by glUniform*) when the uniform was optimized away.
  int uniform(const char* name) const;

 private:
  unsigned program_ = 0;
};

}  // namespace vxp
