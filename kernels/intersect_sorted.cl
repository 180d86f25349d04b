// Stage 2, for scenes with more than one kind of material: the closest hit of each ray in the
// queue, as `intersect` finds it, and the path into one queue per shading kernel by the kind of
// material its ray hit: diffuse, glossy/mirror, glass, and escaped (rays that left the scene, when
// there is an environment; without one, misses go with the diffuse hits and shade_diffuse ends
// them). So each shading kernel runs over one kind of material only, and its work-groups do not
// diverge on the material (Laine, Karras, Aila, "Megakernels Considered Harmful", HPG 2013). The
// order within a queue does not matter: every path's random numbers depend on its key, bounce and
// dimension only.
//
// The partition is done here, while the hit is in registers: against a separate kernel that read
// the hits back to do it, the two cost 3% less (Sphere box, 64 spp, 8 interleaved pairs:
// their kernel time 1.00-1.24x, median 1.03x, lower in one pair; wall time median 1.03x).
#include "common.h"
#include "kinds.h"
#include "queue_append.h"
#include "shared/kernel_args.h"
#include "shared/path_state.h"

// A ray marked escape_only (in the w of its direction, shared/path_state.h; end_dark_last_rays,
// path_vertex.h) can only add light by escaping: it is traced for any hit, farthest child first
// (intersect_any, as a shadow ray towards the environment). Unblocked, it is a miss and goes to
// shade_escaped; blocked, its path ends here, unshaded, with the ray counted in its radiance
// entry's w. A closest hit would have ended it alike: the hit could be no emitter, and roulette
// or the bounce limit ends the path at it. So the film is the same bit for bit.
//
// The rays are the path state's entries 0 .. count (packed, shade.cl); hits[i] = (t, b1, b2,
// as_float(prim)) as in `intersect`; the queue of kind k (<name>_queue, SWELL_ALL_KINDS) gets
// the entries of kind k; queue_counts[count_index + k] counts them.
__kernel void intersect_sorted(SWELL_PARAMS(IntersectSorted)) {
  __local uint group_base[SWELL_MAX_QUEUES];
  // No early return: every work-item must reach the barriers of queue_append.
  uint i = get_global_id(0);
  SceneView scene = SWELL_SCENE_VIEW;
  int active = i < count;
  uint slot = i;
  int prim = -1;
  if (active) {
    float4 o = ray_origin[slot], d = ray_direction[slot];
    if (path_escape_only(d)) {
      if (intersect_any(nodes, blocks, o.xyz, d.xyz, INFINITY, true SWELL_WITH_SCENE(&scene))) {
        radiance[path_entry(o)].w += 1.0f;  // the path ends here, with the ray it traced
        active = 0;
      } else {
        hits[slot] = path_hit(INFINITY, 0.0f, 0.0f, -1);
      }
    } else {
      Hit h = intersect_closest(nodes, blocks, o.xyz, d.xyz, INFINITY SWELL_WITH_SCENE(&scene));
      hits[slot] = path_hit(h.t, h.b1, h.b2, h.prim);
      prim = h.prim;
    }
  }
  // A miss goes to shade_escaped when there is an environment to see, else to shade_diffuse,
  // which ends it.
  int kind = fc->env_kind != SWELL_ENV_NONE ? SWELL_KIND_ESCAPED : SWELL_KIND_DIFFUSE;
  if (prim >= 0) kind = scene.materials[scene.triangles[prim].material].kind;
  uint pushes[SWELL_NUM_KINDS] = {0}, index[SWELL_NUM_KINDS];
  if (active) pushes[kind] = 1;
  queue_append(SWELL_NUM_KINDS, pushes, &queue_counts[count_index], group_scratch, group_base,
               index);
  if (active) {
    __global uint* target = SWELL_QUEUE_OF_KIND;
    target[index[kind]] = slot;
  }
}
