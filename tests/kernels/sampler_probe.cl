// Exposes the samplers (kernels/sampler.h) to tests/sampler_test.cpp.
#include "kernels/probe_args.h"
#include "shading.h"
#include "shared/device_types.h"
#include "shared/kernel_args.h"

// The numbers that dimension `dimension` of `bounce` draws for samples first_sample ..
// first_sample + n - 1 of `pixel`.
__kernel void probe_sampler(SWELL_PARAMS(ProbeSampler)) {
  uint i = get_global_id(0);
  if (i >= n) return;
  out[i] = sampler_uniform(fc, sampler_pixel_id(fc, pixel), first_sample + i, bounce, dimension);
}

// Both numbers of the 2D pair that begins at dimension `first` of `bounce`, by sampler_uniform2:
// out[2i] and out[2i + 1] for sample first_sample + i.
__kernel void probe_sampler_pair(SWELL_PARAMS(ProbeSamplerPair)) {
  uint i = get_global_id(0);
  if (i >= n) return;
  float u, v;
  sampler_uniform2(fc, sampler_pixel_id(fc, pixel), first_sample + i, bounce, first, &u, &v);
  out[2 * i] = u;
  out[2 * i + 1] = v;
}

// Sobol's second dimension at index (i * stride) ^ i (spread over all 32 bits), as
// qmc_sobol_second_reversed gives it: bit-reversed.
__kernel void probe_sobol_second(SWELL_PARAMS(ProbeSobolSecond)) {
  uint i = get_global_id(0);
  if (i >= n) return;
  out[i] = qmc_sobol_second_reversed((i * stride) ^ i);
}

#if SWELL_SHADE_LANES == 8
// The 8-lane sampler (the CPU `shade` kernel's) against the one-path one: work-item i draws for
// pixels 8i .. 8i + 7, sample 8i + 3 (lanes differ in both), and counts the lanes where the wide
// number differs in any bit.
__kernel void probe_sampler_lanes(SWELL_PARAMS(ProbeSamplerLanes)) {
  uint i = get_global_id(0);
  if (i >= n) return;
  uint8 pixel = (uint8)(8 * i) + (uint8)(0, 1, 2, 3, 4, 5, 6, 7);
  uint8 sample = (uint8)(8 * i + 3) + (uint8)(7, 6, 5, 4, 3, 2, 1, 0);
  float lanes[8];
  vstore8(sampler_uniform_lanes(fc, pixel, sample, bounce, dimension), 0, lanes);
  uint p[8], s[8];
  vstore8(pixel, 0, p);
  vstore8(sample, 0, s);
  int bad = 0;
  for (int l = 0; l < 8; ++l) {
    float one = sampler_uniform(fc, p[l], s[l], bounce, dimension);  // (ids, not pixels)
    bad += as_uint(one) != as_uint(lanes[l]) ? 1 : 0;
  }
  mismatches[i] = bad;
}
#endif
