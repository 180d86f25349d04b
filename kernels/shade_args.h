// The argument list of every shading kernel (shade.cl), written once:
// the host binds them in this order for each (host/render/renderer.cpp, Batch::shade).
//   queue[0 .. count): the slots of the paths to shade at `bounce`; the paths that continue go to
//   next_queue and their shadow rays to shadow_queue, whose sizes are
//   queue_counts[count_index] and queue_counts[count_index + 1]; group_scratch is the queue
//   appends' scratch (queue_append.h).
#ifndef SWELL_SHADE_ARGS_H
#define SWELL_SHADE_ARGS_H

#include "scene_view.h"

#define SWELL_SHADE_ARGS                                                                         \
  __constant const FrameConstants *fc, SWELL_SCENE_ARGS, int bounce, __global const uint *queue, \
      uint count, __global const float4 *hits, __global float4 *ray_origin,                      \
      __global float4 *ray_direction, __global float4 *throughput, __global float4 *radiance,    \
      __global const uint2 *path_keys, __global uint *next_queue, __global uint *shadow_queue,   \
      __global float4 *shadow_origin, __global float4 *shadow_direction,                         \
      __global float4 *shadow_contribution, __global uint *queue_counts, int count_index,        \
      __local uint *group_scratch

#endif  // SWELL_SHADE_ARGS_H
