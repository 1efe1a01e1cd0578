// Counters of the passes that look for each pixel's first voxel (the SSBVB filter and the SVO ray tracer):
// slots filled, and the loop steps each filled slot took. Written only when `count_steps` is set, so a
// timed frame pays nothing for them.
#include "gpu_contracts.glsl"
layout(std430, binding = BINDING_MARCH_STATS) buffer MarchStats {
  uint filled;
  uint steps_sum_lo;  // a 64-bit sum of steps, low and high words (carry propagated below)
  uint steps_sum_hi;
  uint steps_max;
};
uniform bool count_steps;

void record_march(uint steps) {
  atomicAdd(filled, 1u);
  uint before = atomicAdd(steps_sum_lo, steps);
  if (before + steps < before) atomicAdd(steps_sum_hi, 1u);
  atomicMax(steps_max, steps);
}
