// Stage 4: any-hit test of the shadow rays; an unblocked ray adds its contribution to the radiance
// entry of its path, entries[i] (shade.cl writes the shadow rays packed, entries 0 .. count). A
// path has at most one shadow ray per bounce, so the add needs no atomics. `shadow` is the
// kernel of opaque scenes; `shadow_cutouts` that of scenes with cut-outs, whose alpha test reads
// the scene (alpha.h).
#include "common.h"
#include "shared/kernel_args.h"
#include "shared/path_state.h"

// Shadow ray i, traced; the scene goes to the traversal with SWELL_WITH_SCENE.
#define SWELL_TRACE_SHADOW(i, scene_arg)                                             \
  {                                                                                  \
    /* The direction reaches the light point at t = 1; w is ShadowRay::far_first. */ \
    float4 d = shadow_direction[i];                                                  \
    if (!intersect_any(nodes, blocks, shadow_origin[i].xyz, d.xyz, 1.0f,             \
                       shadow_far_first(d) SWELL_WITH_SCENE(scene_arg))) {           \
      radiance[entries[i]] += shadow_contribution[i];                                \
    }                                                                                \
  }

__kernel void shadow(SWELL_PARAMS(Shadow)) {
  uint i = get_global_id(0);
#if defined(SWELL_PACKET_TRAVERSAL) && SWELL_BVH_WIDTH == 8
  // The shadow-ray packets candidate (bvh_packet.h): work-item 8j traces rays 8j .. 8j + 7, the
  // others idle.
  if (i % 8 != 0 || i >= count) return;
  RaySetup r[8];
  uint valid = 0;
  for (uint k = 0; k < 8; ++k) {
    uint j = min(i + k, count - 1);
    r[k] = setup_ray(shadow_origin[j].xyz, shadow_direction[j].xyz);
    if (i + k < count) valid |= 1u << k;
  }
  uint occluded = intersect_any_packet(nodes, blocks, r, valid, 1.0f);
  for (uint k = 0; k < 8; ++k) {
    if (((valid & ~occluded) >> k) & 1u) radiance[entries[i + k]] += shadow_contribution[i + k];
  }
  return;
#endif
  if (i >= count) return;
#ifdef SWELL_ALPHA_TEST
  // A scene with cut-outs runs shadow_cutouts (Batch::trace_shadows); this one is never launched.
  return;
#else
  SWELL_TRACE_SHADOW(i, ~)
#endif
}

__kernel void shadow_cutouts(SWELL_PARAMS(ShadowCutouts)) {
  uint i = get_global_id(0);
  if (i >= count) return;
  SceneView scene = SWELL_SCENE_VIEW;
  SWELL_TRACE_SHADOW(i, &scene)
}
