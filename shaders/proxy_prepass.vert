#version 450
// Proxy pre-pass (paper 4.2.2 step 2): the enclosing proxy mesh, in normalized object space.
layout(location = 0) in vec3 position;
uniform mat4 model_view;
uniform mat4 projection;
out vec3 v_normalized;
out vec3 v_view;
void main() {
  vec4 view = model_view * vec4(position, 1.0);
  v_normalized = position;
  v_view = view.xyz;
  gl_Position = projection * view;
}
