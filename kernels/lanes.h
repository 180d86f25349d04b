// Lanes: the shading code written once for any number of paths per work-item.
//
// Why: on a CPU device PoCL runs each work-item as scalar code. It vectorises a kernel across
// work-items only when the kernel has no vector-typed instruction, and the float3 arithmetic of
// shading is full of them (LLVM 15's loop vectorizer refuses any instruction of vector type, and
// PoCL 3.1 offers no option to avoid them). So on a CPU the `shade` kernel gives each work-item
// SWELL_SHADE_LANES paths (8 by default: one AVX register of floats) and runs the shading of all
// of them at once with floatN operations, in the style of ISPC and of Embree's ray packets. On a
// GPU a work-item shades one path, and the same code runs with plain scalars. The megakernel always
// shades one path per work-item.
//
// The shading headers (vec3.h, rng.h, geometry.h, sampling.h, path_vertex.h) are written for a
// lane width SWELL_LANES with the names below; shading.h includes them once for width 1 and once
// more for SWELL_SHADE_LANES. At width N:
//   lane_float, lane_int, lane_uint   floatN, intN, uintN (float, int, uint at width 1)
//   lane_vec3                         a struct of three lane_floats (float3 at width 1)
//   lane_true                         a mask with every lane set (-1 per lane; 1 at width 1)
//   lane_any(m)                       whether any lane of the mask m is set
//   lane_index                        (0, 1, ..., N - 1): each lane's place in the work-item
//   lane_gather_float(E, i)           the lane_float whose lane k is E(i.sk), for a macro E
//   lane_gather_int, lane_gather_uint likewise
//   lane_gather_vec3(E, i)            the lane_vec3 whose lane k is E(i.sk)[0..2]
//   lane_gather_xyz(E, i)             likewise from E(i.sk).xyz, for an E that names a float4
//   lane_for_each(X)                  X(s0, 0) ... X(sN-1, N-1): a statement per lane (macros.h);
//                                     X(, 0) at width 1
//   lane_at(v, c)                     component c of v (v.c; v itself at width 1), for the c
//                                     that lane_for_each passes
//   lane_convert_float, lane_convert_int, lane_as_float, lane_as_int, lane_as_uint: OpenCL's
//                                     conversions
// A per-path `if` becomes a mask (a lane_int from a comparison) and `select`; a branch on a
// frame constant stays a branch. Masks are only ever made from comparisons or lane_true and
// combined with &, | and !, which mean the same at width 1 (0 or 1) and at width N (0 or -1).
// Never build a width-N mask from a scalar 1 or `true`: select and any read the top bit of each
// lane, so a lane holding 1 counts as unset. A frame constant enters a mask as
// `flag ? lane_true : mask`.
//
// This header has no include guard on purpose: it is included again for each width.
// swell: expanded at every include

#ifndef SWELL_LANES
#error "define SWELL_LANES before including lanes.h"
#endif
#include "macros.h"
#include "mask_any.h"

#undef lane_float
#undef lane_int
#undef lane_uint
#undef lane_vec3
#undef lane_true
#undef lane_any
#undef lane_index
#undef lane_gather_float
#undef lane_gather_int
#undef lane_gather_uint
#undef lane_gather_vec3
#undef lane_gather_xyz
#undef lane_convert_float
#undef lane_convert_int
#undef lane_as_float
#undef lane_as_int
#undef lane_as_uint
#undef SWELL_LANE_EACH
#undef lane_for_each
#undef lane_at

#if SWELL_LANES == 1
#define lane_float float
#define lane_int int
#define lane_uint uint
#define lane_vec3 float3
#define lane_true 1
#define lane_any(m) ((m) != 0)
#define lane_index 0u
#define lane_gather_float(E, i) (E(i))
#define lane_gather_int(E, i) (E(i))
#define lane_gather_uint(E, i) (E(i))
#define lane_gather_vec3(E, i) ((float3)(E(i)[0], E(i)[1], E(i)[2]))
#define lane_gather_xyz(E, i) (E(i).xyz)
#define lane_convert_float(x) ((float)(x))
#define lane_convert_int(x) ((int)(x))
#define lane_as_float(x) as_float(x)
#define lane_as_int(x) as_int(x)
#define lane_as_uint(x) as_uint(x)
#define lane_for_each(X) X(, 0)
#define lane_at(v, c) (v)
#else
#if SWELL_LANES == 4
#define lane_index ((uint4)(0u, 1u, 2u, 3u))
#define SWELL_LANE_EACH(E, i, S) E((i).s0) S, E((i).s1) S, E((i).s2) S, E((i).s3) S
#elif SWELL_LANES == 8
#define lane_index ((uint8)(0u, 1u, 2u, 3u, 4u, 5u, 6u, 7u))
// E(i.s0) S, E(i.s1) S, ...: one expression per lane, S a suffix such as [1] (or nothing).
#define SWELL_LANE_EACH(E, i, S) \
  E((i).s0)                      \
  S, E((i).s1) S, E((i).s2) S, E((i).s3) S, E((i).s4) S, E((i).s5) S, E((i).s6) S, E((i).s7) S
#elif SWELL_LANES == 16
#define lane_index ((uint16)(0u, 1u, 2u, 3u, 4u, 5u, 6u, 7u, 8u, 9u, 10u, 11u, 12u, 13u, 14u, 15u))
#define SWELL_LANE_EACH(E, i, S)                                                                 \
  E((i).s0)                                                                                      \
  S, E((i).s1) S, E((i).s2) S, E((i).s3) S, E((i).s4) S, E((i).s5) S, E((i).s6) S, E((i).s7) S,  \
      E((i).s8) S, E((i).s9) S, E((i).sa) S, E((i).sb) S, E((i).sc) S, E((i).sd) S, E((i).se) S, \
      E((i).sf) S
#else
#error "SWELL_LANES must be 1, 4, 8 or 16"
#endif
#define lane_for_each(X) SWELL_CAT(SWELL_LANES_, SWELL_LANES)(X)
#define lane_at(v, c) (v).c
#define lane_float SWELL_CAT(float, SWELL_LANES)
#define lane_int SWELL_CAT(int, SWELL_LANES)
#define lane_uint SWELL_CAT(uint, SWELL_LANES)
#define lane_vec3 Vec3
#define lane_true ((lane_int)(-1))
// mask_any.h, not any(), which PoCL lowers to a branch per pair of lanes.
#define lane_any(m) SWELL_CAT(any_of, SWELL_LANES)(m)
#define lane_gather_float(E, i) ((lane_float)(SWELL_LANE_EACH(E, i, )))
#define lane_gather_int(E, i) ((lane_int)(SWELL_LANE_EACH(E, i, )))
#define lane_gather_uint(E, i) ((lane_uint)(SWELL_LANE_EACH(E, i, )))
#define lane_gather_vec3(E, i)                                                           \
  v3((lane_float)(SWELL_LANE_EACH(E, i, [0])), (lane_float)(SWELL_LANE_EACH(E, i, [1])), \
     (lane_float)(SWELL_LANE_EACH(E, i, [2])))
#define lane_gather_xyz(E, i)                                                          \
  v3((lane_float)(SWELL_LANE_EACH(E, i, .x)), (lane_float)(SWELL_LANE_EACH(E, i, .y)), \
     (lane_float)(SWELL_LANE_EACH(E, i, .z)))
#define lane_convert_float(x) SWELL_CAT(convert_float, SWELL_LANES)(x)
#define lane_convert_int(x) SWELL_CAT(convert_int, SWELL_LANES)(x)
#define lane_as_float(x) SWELL_CAT(as_float, SWELL_LANES)(x)
#define lane_as_int(x) SWELL_CAT(as_int, SWELL_LANES)(x)
#define lane_as_uint(x) SWELL_CAT(as_uint, SWELL_LANES)(x)
#endif
