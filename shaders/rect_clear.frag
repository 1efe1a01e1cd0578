#version 450
// The pre-pass targets' clear values inside a batched instance's rectangle (rect_clear.vert): no entry,
// and the depth a clear of the pre-pass depth target writes.
uniform float clear_depth;
layout(location = 0) out vec4 entry;
layout(location = 1) out vec4 world;
void main() {
  entry = vec4(0.0);
  world = vec4(0.0);
  gl_FragDepth = clear_depth;
}
