#version 450
// Target 0: the normalized object-space entry (where the filter starts marching), w = +1 for a front face,
// -1 for a back face (the eye is inside the proxy); target 1: the view-space (camera-relative) position, w = the
// object's id (paper 4.2.2 step 2: "the second will be used to handle scenes with numerous objects").
in vec3 v_normalized;
in vec3 v_view;
uniform float object_id;
layout(location = 0) out vec4 entry;
layout(location = 1) out vec4 world;
void main() {
  entry = vec4(v_normalized, gl_FrontFacing ? 1.0 : -1.0);
  world = vec4(v_view, object_id);
}
