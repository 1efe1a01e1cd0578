// Counters of the passes that look for each pixel's first voxel (the SSBVB filter and the SVO ray tracer): the
// pixels they marched (whose march took a step), the slots they filled, and the steps of every marched pixel,
// hits and misses, so that the two modes' costs compare. Written only when `count_steps` is set, so a timed frame
// pays nothing for them.
#include "gpu_contracts.glsl"
layout(std430, binding = BINDING_MARCH_STATS) buffer MarchStats {
  uint filled;
  uint marched;
  uint steps_sum_lo;  // a 64-bit sum of steps, low and high words (carry propagated below)
  uint steps_sum_hi;
  uint steps_max;
  uint reserved[3];
};
uniform bool count_steps;

void record_march(uint steps, bool hit) {
  if (steps == 0u) return;
  atomicAdd(marched, 1u);
  if (hit) atomicAdd(filled, 1u);
  uint before = atomicAdd(steps_sum_lo, steps);
  if (before + steps < before) atomicAdd(steps_sum_hi, 1u);
  atomicMax(steps_max, steps);
}
