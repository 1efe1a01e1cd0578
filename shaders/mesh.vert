#version 450
// Triangle objects (the `mesh` reference and the triangles of a mixed scene), positions relative to the
// mesh's own centre so that floats stay precise far from the origin.
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec3 colour;  // linear
layout(location = 3) in uint material;  // the triangle's, in the mesh's material table
layout(location = 4) in vec2 uv;        // glTF convention, v down (the mask's row 0 is the image's top)
layout(location = 5) in float alpha;    // the alpha mask's factor
uniform mat4 model_view;
uniform mat4 projection;
uniform mat3 normal_to_view;
out vec3 v_view;
out vec3 v_normal;
out vec3 v_colour;
flat out uint v_material;
out vec2 v_uv;
out float v_alpha;
void main() {
  vec4 view = model_view * vec4(position, 1.0);
  v_view = view.xyz;
  v_normal = normal_to_view * normal;
  v_colour = colour;
  v_material = material;
  v_uv = uv;
  v_alpha = alpha;
  gl_Position = projection * view;
}
