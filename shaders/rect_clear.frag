#version 450
// The pre-pass targets' clear values inside a layer's rectangles (rect_clear.vert): no face (+inf, +inf, which MIN
// blending keeps until a face is drawn) and no instance.
layout(location = 0) out vec2 span;
layout(location = 1) out uint instance_plus_one;
void main() {
  const float kNone = uintBitsToFloat(0x7F800000u);
  span = vec2(kNone);
  instance_plus_one = 0u;
}
