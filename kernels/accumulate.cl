// Stage 5: add the radiance of a finished batch of paths to the film, without float atomics.
//
// film_sum.w sums the rays the paths traced (radiance.w), for the throughput report.
//
// Work-item j owns one pixel of the batch and adds that pixel's samples in increasing sample
// order. Batches run in sample order too, so every pixel's sum is formed in the same order
// whatever the wavefront size: the image is bit-identical across --paths on one device.
#include "common.h"
#include "shared/kernel_args.h"

__kernel void accumulate(SWELL_PARAMS(Accumulate)) {
  uint j = get_global_id(0);
  if (j >= min(count, num_pixels)) return;
  uint pixel = (uint)((first_sample + j) % num_pixels);
  float4 sum = film_sum[pixel];
  uint n = film_count[pixel];
  for (uint i = j; i < count; i += num_pixels) {
    float4 l = radiance[i];
    // A NaN or infinite sample (or one that would overflow the sum) would poison the pixel for
    // good: drop it, as a black sample, and count it. The sum is always finite, so testing the
    // new sum catches a non-finite sample too.
    float4 next = sum + l;
    if (all(isfinite(next.xyz))) {
      sum = next;
    } else {
      sum.w += l.w;
      atomic_inc(&counters[SWELL_COUNTER_NONFINITE]);
    }
    ++n;
  }
  film_sum[pixel] = sum;
  film_count[pixel] = n;
}
