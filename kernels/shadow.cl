// Stage 4: any-hit test of the shadow rays; an unblocked ray adds its contribution to the radiance
// entry of its path, entries[i] (shade.cl writes the shadow rays packed, entries 0 .. count). A
// path has at most one shadow ray per bounce, so the add needs no atomics.
#include "common.h"
#include "shared/kernel_args.h"
#include "shared/path_state.h"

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
  // The direction reaches the light point at t = 1; w is ShadowRay::far_first.
  float4 d = shadow_direction[i];
  if (!intersect_any(nodes, blocks, shadow_origin[i].xyz, d.xyz, 1.0f, shadow_far_first(d))) {
    radiance[entries[i]] += shadow_contribution[i];
  }
}
