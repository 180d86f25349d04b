// Stage 3b: the paths whose ray left the scene (intersect_sorted's escaped queue, when there is an
// environment) add the environment's radiance, weighted by MIS against light sampling
// (add_environment, path_vertex.h), and end. One path per work-item: the work is one map lookup.
#include "common.h"

__kernel void shade_escaped(__constant const FrameConstants* fc, SWELL_SCENE_ARGS,
                            __global const uint* queue, uint count,
                            __global const float4* ray_direction, __global const float4* throughput,
                            __global float4* radiance) {
  uint i = get_global_id(0);
  if (i >= count) return;
  uint slot = queue[i];
  SceneView scene = SWELL_SCENE_VIEW;
  PathState p;
  p.direction = ray_direction[slot].xyz;
  p.throughput = throughput[slot].xyz;
  p.bsdf_pdf = throughput[slot].w;
  p.radiance = radiance[slot].xyz;
  p.rays = radiance[slot].w;
  shade_escaped_vertex(fc, &scene, lane_true, &p);
  radiance[slot] = (float4)(p.radiance, p.rays);
}
