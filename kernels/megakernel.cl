// The megakernel: each work-item runs one whole path with the same device functions the wavefront
// stages use (camera_ray, intersect_closest, shade_vertex for diffuse materials and
// shade_material_vertex for the others, add_environment for escaped rays, intersect_any), so both
// integrators compute the same estimator from the same random numbers. Its radiance goes through
// the same accumulate kernel. The comparison of Laine, Karras and Aila, "Megakernels Considered
// Harmful" (HPG 2013).
#include "common.h"

__kernel void megakernel(__constant const FrameConstants* fc, __global const BvhNode* nodes,
                         __global const TriangleBlock* blocks, SWELL_SCENE_ARGS, ulong first_sample,
                         uint count, __global float4* radiance) {
  uint i = get_global_id(0);
  if (i >= count) return;
  SceneView scene = SWELL_SCENE_VIEW;
  ulong s = first_sample + i;
  ulong num_pixels = (ulong)fc->width * (ulong)fc->height;
  uint pixel = (uint)(s % num_pixels);
  PathState p;
  p.key = path_key(fc->seed, pixel, (uint)(s / num_pixels));
  camera_ray(fc, pixel, p.key, &p.origin, &p.direction);
  p.throughput = (float3)(1.0f);
  p.radiance = (float3)(0.0f);
  p.bsdf_pdf = 0.0f;
  p.rays = 0.0f;
  for (int bounce = 0;; ++bounce) {
    Hit hit = intersect_closest(nodes, blocks, p.origin, p.direction, INFINITY);
    if (hit.prim < 0 && fc->env_kind != SWELL_ENV_NONE) {  // shade_escaped's path
      p.rays += 1.0f;
      add_environment(fc, &scene, lane_true, &p);
      break;
    }
    ShadowRay sr;
    int has_shadow;
    // The shading kernel sort_hits would choose; a miss is shade_vertex's (it ends the path).
    int kind = hit.prim >= 0 ? materials[triangles[hit.prim].material].kind : SWELL_KIND_DIFFUSE;
    // One path per work-item: width 1 of the shading code, its one lane active.
    int continues =
        kind == SWELL_KIND_DIFFUSE
            ? shade_vertex(fc, &scene, bounce, lane_true, hit, &p, &sr, &has_shadow)
            : shade_material_vertex(fc, &scene, bounce, lane_true, hit, &p, &sr, &has_shadow);
    if (has_shadow && !intersect_any(nodes, blocks, sr.origin, sr.direction, 1.0f)) {
      p.radiance += sr.contribution;
    }
    if (!continues) break;
  }
  radiance[i] = (float4)(p.radiance, p.rays);
}
