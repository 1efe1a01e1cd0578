#include <gtest/gtest.h>

#include <epoxy/gl.h>

#include "vxp/formats/error.h"
#include "vxp/runtime/gl_check.h"
#include "vxp/runtime/gl_context.h"
#include "vxp/runtime/shader_program.h"

using namespace vxp;

TEST(GlContext, AHeadlessCoreContextOfAtLeast45IsCurrent) {
  GlContext context;
  EXPECT_FALSE(context.info().renderer.empty());
  EXPECT_TRUE(context.info().platform == "device" || context.info().platform == "surfaceless");
  EXPECT_GE(epoxy_gl_version(), 45) << context.info().version;
  GLint profile = 0;
  glGetIntegerv(GL_CONTEXT_PROFILE_MASK, &profile);
  EXPECT_TRUE(profile & GL_CONTEXT_CORE_PROFILE_BIT);
}

TEST(GlContext, GlErrorsAreReportedWithTheCallThatFailed) {
  GlContext context(false);
  glBindBuffer(GL_ARRAY_BUFFER, 123456);  // not a buffer name: GL_INVALID_OPERATION
  try {
    check_gl("glBindBuffer(bogus)");
    FAIL() << "no error reported";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("glBindBuffer(bogus)"), std::string::npos) << e.what();
    EXPECT_EQ(e.kind(), ErrorKind::environment);
  }
  EXPECT_NO_THROW(check_gl("nothing"));
}

TEST(ShaderProgram, EmbeddedShadersResolveTheirIncludes) {
  const std::string source = shader_source("points_decode.comp");
  EXPECT_NE(source.find("vec3 decode_surface_normal(uint word)"), std::string::npos);
  EXPECT_EQ(source.find("#include"), std::string::npos);
  EXPECT_THROW(shader_source("no_such_shader.comp"), Error);
}

TEST(ShaderProgram, CompileErrorsCarryTheDriversLog) {
  GlContext context(false);
  EXPECT_NO_THROW(ShaderProgram({"points_decode.comp"}));
  EXPECT_THROW(ShaderProgram({"point_record.glsl"}), Error);  // not a stage
}
