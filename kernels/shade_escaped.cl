// Stage 3b: the paths whose ray left the scene (intersect_sorted's escaped queue, when there is an
// environment) add the environment's radiance, weighted by MIS against light sampling
// (add_environment, path_vertex.h), and end. One path per work-item: the work is one map lookup.
#include "common.h"
#include "shared/kernel_args.h"
#include "shared/path_state.h"

__kernel void shade_escaped(SWELL_PARAMS(ShadeEscaped)) {
  uint i = get_global_id(0);
  if (i >= count) return;
  uint at = queue[i];
  uint entry = path_entry(ray_origin[at]);  // the sample's entry in the batch
  SceneView scene = SWELL_SCENE_VIEW;
  PathState p;
  p.direction = ray_direction[at].xyz;
  p.throughput = throughput[at].xyz;
  p.bsdf_pdf = path_bsdf_pdf(throughput[at]);
  p.radiance = radiance[entry].xyz;
  p.rays = radiance[entry].w;
  shade_escaped_vertex(fc, &scene, lane_true, &p);
  radiance[entry] = (float4)(p.radiance, p.rays);
}
