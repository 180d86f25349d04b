// Stage 1: camera rays for `count` consecutive pixel samples, the batch's entries `first_entry`
// .. `first_entry + count` (global sample index first_sample + entry). Samples are numbered pass by
// pass (sample s is pixel s % P of pass s / P, P pixels), so a batch touches a contiguous run of
// pixels and accumulate can add in sample order.
//
// The new paths are written, packed, to entries first_slot .. first_slot + count of the path state
// (shade.cl): at the start of a batch from 0, later after the paths that continue from the last
// bounce (path regeneration, which keeps the wavefront full while the batch has samples left;
// host/render/renderer.cpp). What stays with the sample, its sampler key and its radiance, is
// kept in the sample's entry of the batch, which the path's ray carries in its origin's w (its
// bounce in its direction's w: shared/path_state.h), so only the ray and the throughput move from
// bounce to bounce.
//
// Each work-item makes the rays of SWELL_SHADE_LANES consecutive samples, as the shade kernels
// shade that many paths (lanes.h): the camera's two sampler dimensions are drawn for all of them at
// once in vector lanes (zsobol's twelve-odd digit permutations ran scalar, one path at a time,
// and made raygen four times slower than with independent numbers), the rest one lane at a time.
#include "common.h"
#include "shared/kernel_args.h"
#include "shared/path_state.h"

#include "lane_names_on.h"

__kernel void raygen(SWELL_PARAMS(Raygen)) {
  uint first = get_global_id(0) * SWELL_LANES;
  if (first >= count) return;
  ulong num_pixels = (ulong)fc->width * (ulong)fc->height;
  lane_uint pixel, id, sample;
#define SWELL_LOCATE_LANE(l, k)                               \
  {                                                           \
    ulong s = first_sample + first_entry + first + k;         \
    lane_at(pixel, l) = (uint)(s % num_pixels);               \
    lane_at(sample, l) = (uint)(s / num_pixels);              \
    lane_at(id, l) = sampler_pixel_id(fc, lane_at(pixel, l)); \
  }
  lane_for_each(SWELL_LOCATE_LANE);
#undef SWELL_LOCATE_LANE
  lane_float jx, jy;
  sampler_uniform2(fc, id, sample, -1, SWELL_RNG_CAMERA_X, &jx, &jy);
#define SWELL_WRITE_LANE(l, k)                                                                   \
  if (first + k < count) {                                                                       \
    uint i = first + k;                                                                          \
    uint slot = first_slot + i;                                                                  \
    uint entry = first_entry + i;                                                                \
    float3 o, d;                                                                                 \
    camera_ray_at(fc, lane_at(pixel, l), lane_at(jx, l), lane_at(jy, l), &o, &d);                \
    /* w: the sample's entry in the batch; the bounce, 0 */                                      \
    ray_origin[slot] = (float4)(o, path_entry_w(entry));                                         \
    ray_direction[slot] = (float4)(d, path_bounce_w(0, 0));                                      \
    throughput[slot] = (float4)(1.0f, 1.0f, 1.0f, 0.0f); /* w: bsdf pdf, 0 for a camera ray */   \
    radiance[entry] = (float4)(0.0f);                                                            \
    path_keys[entry] = (uint2)(lane_at(id, l), lane_at(sample, l)); /* what the sampler needs */ \
  }
  lane_for_each(SWELL_WRITE_LANE);
#undef SWELL_WRITE_LANE
}

#include "lane_names_off.h"
