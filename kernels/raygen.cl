// Stage 1: camera rays for `count` consecutive pixel samples starting at global sample index
// `first_sample`. Samples are numbered pass by pass (sample s is pixel s % P of pass s / P, P
// pixels), so a batch touches a contiguous run of pixels and accumulate can add in sample order.
#include "common.h"

__kernel void raygen(__constant const FrameConstants* fc, ulong first_sample, uint count,
                     __global float4* ray_origin, __global float4* ray_direction,
                     __global float4* throughput, __global float4* radiance,
                     __global uint2* path_keys, __global uint* queue) {
  uint i = get_global_id(0);
  if (i >= count) return;
  ulong s = first_sample + i;
  ulong num_pixels = (ulong)fc->width * (ulong)fc->height;
  uint pixel = (uint)(s % num_pixels);
  uint sample = (uint)(s / num_pixels);
  float3 o, d;
  camera_ray(fc, pixel, sample, &o, &d);
  ray_origin[i] = (float4)(o, 0.0f);
  ray_direction[i] = (float4)(d, 0.0f);
  throughput[i] = (float4)(1.0f, 1.0f, 1.0f, 0.0f);  // w: bsdf pdf, 0 for a camera ray
  radiance[i] = (float4)(0.0f);
  path_keys[i] = (uint2)(sampler_pixel_id(fc, pixel), sample);  // what the sampler needs
  queue[i] = i;
}
