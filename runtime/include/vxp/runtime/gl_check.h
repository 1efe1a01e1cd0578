// GL error checking: every GL call that can fail in a way the program must know about is followed by
// check_gl("glCall(...)"), which throws with the call's name instead of letting a later pass draw garbage.
#pragma once

namespace vxp {

// Throws vxp::Error (environment) naming `call` and the GL error if glGetError() reports one.
void check_gl(const char* call);

}  // namespace vxp
