// The megakernel: each work-item runs one whole path with the same device functions the wavefront
// stages use (camera_ray, intersect_closest, shade_vertex for diffuse materials and
// shade_material_vertex for the others, add_environment for escaped rays, intersect_any), so both
// integrators compute the same estimator from the same random numbers. Its radiance goes through
// the same accumulate kernel. The comparison of Laine, Karras and Aila, "Megakernels Considered
// Harmful" (HPG 2013).
//
// The same loop finishes the wavefront's tail (finish_paths): once few paths are left in flight,
// a bounce of the wavefront costs more in launches and synchronisations than in work, so the
// paths left run their remaining bounces in one launch, as Cycles X does on GPUs.
#include "common.h"
#include "kinds.h"
#include "shared/kernel_args.h"
#include "shared/path_state.h"

// Runs path p from `first_bounce` (the bounce whose ray p->origin, p->direction is) to its end.
// The order of operations is the wavefront's for each path: closest hit, shading by the kind
// intersect_sorted would choose, the shadow ray's contribution, the next bounce.
SWELL_INLINE void trace_path(__constant const FrameConstants* fc, __global const BvhNode* nodes,
                             __global const TriangleBlock* blocks, const SceneView* scene,
                             int first_bounce, PathState* p) {
  for (int bounce = first_bounce;; ++bounce) {
    Hit hit =
        intersect_closest(nodes, blocks, p->origin, p->direction, INFINITY SWELL_WITH_SCENE(scene));
    if (hit.prim < 0 && fc->env_kind != SWELL_ENV_NONE) {  // shade_escaped's path
      shade_escaped_vertex(fc, scene, lane_true, p);
      return;
    }
    ShadowRay sr;
    int has_shadow;
    // The shading kernel intersect_sorted would choose; a miss is shade_vertex's (it ends the
    // path).
    int kind = hit.prim >= 0 ? scene->materials[scene->triangles[hit.prim].material].kind
                             : SWELL_KIND_DIFFUSE;
    // One path per work-item: width 1 of the shading code, its one lane active.
    int continues = SWELL_SHADE_BY_KIND((fc, scene, bounce, lane_true, hit, p, &sr, &has_shadow));
    if (has_shadow && !intersect_any(nodes, blocks, sr.origin, sr.direction, 1.0f,
                                     sr.far_first != 0.0f SWELL_WITH_SCENE(scene))) {
      p->radiance += sr.contribution;
    }
    if (!continues) return;
  }
}

__kernel void megakernel(SWELL_PARAMS(Megakernel)) {
  uint i = get_global_id(0);
  if (i >= count) return;
  SceneView scene = SWELL_SCENE_VIEW;
  ulong s = first_sample + i;
  ulong num_pixels = (ulong)fc->width * (ulong)fc->height;
  uint pixel = (uint)(s % num_pixels);
  PathState p;
  p.pixel_id = sampler_pixel_id(fc, pixel);
  p.sample = (uint)(s / num_pixels);
  camera_ray(fc, pixel, p.sample, &p.origin, &p.direction);
  p.throughput = (float3)(1.0f);
  p.radiance = (float3)(0.0f);
  p.bsdf_pdf = 0.0f;
  p.rays = 0.0f;
  trace_path(fc, nodes, blocks, &scene, 0, &p);
  radiance[i] = (float4)(p.radiance, p.rays);
}

// The wavefront's tail: the paths of the state's entries 0 .. count (packed, shade.cl), each at
// its own bounce, run to their end; their radiance is left in their sample's entry of the batch
// for accumulate (the w of the ray's origin and direction: shared/path_state.h).
__kernel void finish_paths(SWELL_PARAMS(FinishPaths)) {
  uint i = get_global_id(0);
  if (i >= count) return;
  float4 o = ray_origin[i], d = ray_direction[i];
  uint entry = path_entry(o);
  SceneView scene = SWELL_SCENE_VIEW;
  PathState p;
  p.origin = o.xyz;
  p.direction = d.xyz;
  p.throughput = throughput[i].xyz;
  p.bsdf_pdf = path_bsdf_pdf(throughput[i]);
  p.radiance = radiance[entry].xyz;
  p.rays = radiance[entry].w;
  p.pixel_id = path_keys[entry].x;
  p.sample = path_keys[entry].y;
  float rays_before = p.rays;
  // An escape_only ray is traced for its closest hit here, which ends it alike.
  trace_path(fc, nodes, blocks, &scene, path_bounce(d), &p);
  radiance[entry] = (float4)(p.radiance, p.rays);
  // The rays this kernel traced, for the throughput report (a path's count is an exact integer).
  atomic_add(&counters[SWELL_COUNTER_FINISH_RAYS], (uint)(p.rays - rays_before));
}
