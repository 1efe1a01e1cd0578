// The GPU point record (runtime/include/vxp/runtime/gpu_point_cloud.h): a 32-bit surface word a point,
//   bits 0-11: octahedral normal x, snorm12; bits 12-23: y, snorm12; bits 24-31: the surface plane's offset from
//   the cell centre along the normal, snorm8 in units of surface_offset_unit cells,
// and, where the level's points differ in them, an RGB565 sRGB colour and a material index. Shared by every pass
// that reads points (filter, billboards, resolve, decode).

// The octahedral unit normal of a surface word (Cigolle et al. 2014).
vec3 decode_surface_normal(uint word) {
  vec2 p = vec2(ivec2(int(word << 20) >> 20, int(word << 8) >> 20)) / 2047.0;
  vec3 n = vec3(p.x, p.y, 1.0 - abs(p.x) - abs(p.y));
  float t = max(-n.z, 0.0);
  n.x += n.x >= 0.0 ? -t : t;
  n.y += n.y >= 0.0 ? -t : t;
  return normalize(n);
}

// The surface plane's offset, in surface units (-127..127).
float decode_surface_offset(uint word) { return float(int(word) >> 24); }

vec3 decode_rgb565(uint c) { return vec3(float(c & 31u) / 31.0, float((c >> 5) & 63u) / 63.0, float(c >> 11) / 31.0); }
