#version 450
// Proxy pre-pass (paper 4.2.2 step 2): the enclosing proxy mesh, in normalized object space. One instanced draw
// for one or many instances of one package, each placed by its entry in the frame's instance table
// (instance_base + gl_InstanceID).
layout(location = 0) in vec3 position;
uniform mat4 projection;
out vec3 v_view;
#include "pixel_ray.glsl"
#include "instance_table.glsl"
uniform int instance_base;
flat out int v_instance;
void main() {
  v_instance = instance_base + gl_InstanceID;
  mat4 model_view = frame_instances[v_instance].model_view;
  vec4 view = model_view * vec4(position, 1.0);
  v_view = view.xyz;
  gl_Position = projection * view;
}
