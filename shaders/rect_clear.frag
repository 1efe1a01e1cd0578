#version 450
// The pre-pass targets' clear values inside a layer's rectangles (instance_rect.vert): no face (+inf in every
// channel, which MIN blending keeps until a face is drawn) and no instance.
layout(location = 0) out vec4 span;
layout(location = 1) out uint instance_plus_one;
void main() {
  const float kNone = uintBitsToFloat(0x7F800000u);
  span = vec4(kNone);
  instance_plus_one = 0u;
}
