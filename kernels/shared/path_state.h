// What the w components of the path state hold, and the one place they are read and written.
//
// A wavefront path's ray is two float4s of the state (SWELL_PATH_RAYS,
// kernels/shared/kernel_args.h) whose w components carry what would otherwise take two more
// buffers:
//   origin.w      the path's sample entry in the batch, the index of its radiance and path_keys:
//                 what stays with the sample while the ray moves from bounce to bounce (raygen.cl)
//   direction.w   its bounce, 0 for a camera ray, negated for an escape_only ray (a ray that can
//                 only add light by escaping: end_dark_last_rays, path_vertex.h)
//   throughput.w  the pdf of the BSDF sample that made the ray, 0 for a camera ray
// Both are stored as floats, exact below 2^24 (the host keeps a batch below it): stored as bit
// patterns they were denormals, and the traversal's float4 arithmetic on them made `intersect`
// 25% slower on PoCL. A hit is (t, b1, b2, as_float(prim)), prim < 0 for a miss, and a shadow
// ray's direction.w is ShadowRay::far_first.
//
// Compiled as OpenCL C by the kernels and as C++ by the host (Batch::record_rays, the tests), on
// float4 and cl_float4 alike.
#ifndef SWELL_PATH_STATE_H
#define SWELL_PATH_STATE_H

// Macros rather than functions, so each is the very expression the kernels would write by hand:
// an inlined function reached the optimiser in another order and changed intersect_sorted's code.
#ifdef __OPENCL_C_VERSION__
#define SWELL_PATH_W(v) (v).w
#else
#include <CL/cl_platform.h>

#include <cmath>
#define SWELL_PATH_W(v) (v).s[3]
#endif

// The sample entry of the path whose ray starts at `origin`, and the w of an origin that
// carries the sample entry `entry`.
#define path_entry(origin) ((unsigned int)SWELL_PATH_W(origin))
#define path_entry_w(entry) ((float)(entry))

// The bounce of the ray `direction` (whether escape_only or not), whether it is escape_only
// (traced for any hit, towards the environment), whether it is a camera ray (bounce 0), and the
// w of a direction at `bounce`, escape_only or not (bounce > 0 when escape_only).
#define path_bounce(direction) ((int)fabs(SWELL_PATH_W(direction)))
#define path_escape_only(direction) (SWELL_PATH_W(direction) < 0.0f)
#define path_camera_ray(direction) (SWELL_PATH_W(direction) == 0.0f)
#define path_bounce_w(bounce, escape_only) ((float)((escape_only) ? -(bounce) : (bounce)))

// The pdf of the BSDF sample that made the ray whose throughput is `throughput`.
#define path_bsdf_pdf(throughput) SWELL_PATH_W(throughput)

// Whether the shadow ray `direction` is traced farthest child first (ShadowRay::far_first).
#define shadow_far_first(direction) (SWELL_PATH_W(direction) != 0.0f)

#ifdef __OPENCL_C_VERSION__
// A hit as the state stores it, and its primitive.
#define path_hit(t, b1, b2, prim) ((float4)((t), (b1), (b2), as_float(prim)))
#define path_hit_prim(hit) as_int((hit).w)

// The same w components at the width of the shading code's lanes (lanes.h), for the code written
// with the lane names: lane_path_entry_w(entry) for a lane_uint of entries, and
// lane_path_bounce_w(bounce, escape_only) for a lane_int of bounces and a lane mask.
#define lane_path_entry_w(entry) lane_convert_float(entry)
#define lane_path_bounce_w(bounce, escape_only) \
  lane_convert_float(select((bounce), -(bounce), (escape_only)))
#else
// The ray origin with its w cleared: the sample entry means nothing outside the render.
inline cl_float4 path_without_entry(cl_float4 origin) {
  SWELL_PATH_W(origin) = 0.0f;
  return origin;
}
#endif

#endif  // SWELL_PATH_STATE_H
