// The lod_points record of formats/SPEC.md ("lod_points"): five 32-bit words a point.
//   word 0: cell.x | cell.y << 16      word 1: cell.z | material << 16
//   word 2: octahedral normal, snorm16 x2    word 3: uv, unorm16 x2    word 4: base colour RGBA8 sRGB
// Shared by every pass that reads points (decode, filter, points mode).

struct Point {
  uvec3 cell;
  uint material;
  vec3 normal;
  vec2 uv;
  vec4 srgba;
};

vec3 decode_octahedral(uint octahedral) {
  vec2 p = unpackSnorm2x16(octahedral);
  vec3 n = vec3(p.x, p.y, 1.0 - abs(p.x) - abs(p.y));
  float t = max(-n.z, 0.0);
  n.x += n.x >= 0.0 ? -t : t;
  n.y += n.y >= 0.0 ? -t : t;
  return normalize(n);
}

Point decode_point(uint w0, uint w1, uint w2, uint w3, uint w4) {
  Point p;
  p.cell = uvec3(w0 & 0xffffu, w0 >> 16, w1 & 0xffffu);
  p.material = w1 >> 16;
  p.normal = decode_octahedral(w2);
  p.uv = unpackUnorm2x16(w3);
  p.srgba = unpackUnorm4x8(w4);
  return p;
}
