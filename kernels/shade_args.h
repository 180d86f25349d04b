// The argument list of every shading kernel (shade.cl), written once:
// the host binds them in this order for each (host/render/renderer.cpp, Batch::shade).
//   queue[0 .. count): where the paths to shade are in this bounce's state (ray_origin,
//   ray_direction, throughput). A path's sample entry in the batch is (uint)ray_origin[i].w:
//   its radiance is radiance[entry] and its sampler key path_keys[entry]; its bounce is
//   (int)ray_direction[i].w. The paths that continue are written, packed, to the next
//   bounce's state (next_*) and their shadow rays to the shadow arrays (shadow_*), whose sizes
//   are queue_counts[count_index] and queue_counts[count_index + 1]; group_scratch is the queue
//   appends' scratch (queue_append.h).
#ifndef SWELL_SHADE_ARGS_H
#define SWELL_SHADE_ARGS                                                                         \
  __constant const FrameConstants *fc, SWELL_SCENE_ARGS, __global const uint *queue, uint count, \
      __global const float4 *hits, __global const float4 *ray_origin,                            \
      __global const float4 *ray_direction, __global const float4 *throughput,                   \
      __global float4 *next_origin, __global float4 *next_direction,                             \
      __global float4 *next_throughput, __global const uint2 *path_keys,                         \
      __global float4 *radiance, __global float4 *shadow_origin,                                 \
      __global float4 *shadow_direction, __global float4 *shadow_contribution,                   \
      __global uint *shadow_entry, __global uint *queue_counts, int count_index,                 \
      __local uint *group_scratch

#endif  // SWELL_SHADE_ARGS_H
