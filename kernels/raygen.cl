// Stage 1: camera rays for `count` consecutive pixel samples starting at global sample index
// `first_sample`. Samples are numbered pass by pass (sample s is pixel s % P of pass s / P, P
// pixels), so a batch touches a contiguous run of pixels and accumulate can add in sample order.
//
// Each work-item makes the rays of SWELL_SHADE_LANES consecutive samples, as the shade kernels
// shade that many paths (lanes.h): the camera's two sampler dimensions are drawn for all of them at
// once in vector lanes (zsobol's twelve-odd digit permutations ran scalar, one path at a time,
// and made raygen four times slower than with independent numbers), the rest one lane at a time.
#include "common.h"
#include "lane_names_on.h"

__kernel void raygen(__constant const FrameConstants* fc, ulong first_sample, uint count,
                     __global float4* ray_origin, __global float4* ray_direction,
                     __global float4* throughput, __global float4* radiance,
                     __global uint2* path_keys, __global uint* queue) {
  uint first = get_global_id(0) * SWELL_LANES;
  if (first >= count) return;
  ulong num_pixels = (ulong)fc->width * (ulong)fc->height;
  lane_uint pixel, id, sample;
#define SWELL_LOCATE_LANE(l, k)                               \
  {                                                           \
    ulong s = first_sample + first + k;                       \
    lane_at(pixel, l) = (uint)(s % num_pixels);               \
    lane_at(sample, l) = (uint)(s / num_pixels);              \
    lane_at(id, l) = sampler_pixel_id(fc, lane_at(pixel, l)); \
  }
  lane_for_each(SWELL_LOCATE_LANE);
#undef SWELL_LOCATE_LANE
  lane_float jx, jy;
  sampler_uniform2(fc, id, sample, -1, SWELL_RNG_CAMERA_X, &jx, &jy);
#define SWELL_WRITE_LANE(l, k)                                                               \
  if (first + k < count) {                                                                   \
    uint i = first + k;                                                                      \
    float3 o, d;                                                                             \
    camera_ray_at(fc, lane_at(pixel, l), lane_at(jx, l), lane_at(jy, l), &o, &d);            \
    ray_origin[i] = (float4)(o, 0.0f);                                                       \
    ray_direction[i] = (float4)(d, 0.0f);                                                    \
    throughput[i] = (float4)(1.0f, 1.0f, 1.0f, 0.0f); /* w: bsdf pdf, 0 for a camera ray */  \
    radiance[i] = (float4)(0.0f);                                                            \
    path_keys[i] = (uint2)(lane_at(id, l), lane_at(sample, l)); /* what the sampler needs */ \
    queue[i] = i;                                                                            \
  }
  lane_for_each(SWELL_WRITE_LANE);
#undef SWELL_WRITE_LANE
}

#include "lane_names_off.h"
