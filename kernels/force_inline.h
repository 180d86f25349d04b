// SWELL_INLINE: a device function that must be inlined into its caller.
//
// PoCL's LLVM inliner works to a cost threshold, and the traversal functions sit just above it
// (intersect_block costs 675 against a threshold of 674, per POCL_VECTORIZER_REMARKS=1): left to
// itself it calls them, passing the ray setup and the 8-wide results through stack memory at
// every triangle block. Forcing the inlining keeps them in registers. Clang-based compilers
// (PoCL, and the LLVM-based GPU drivers) take the attribute; any other compiler gets plain inline.
//
// It is also what makes a large function with several callers portable: under OpenCL C's C99
// inline rules a plain `inline` function has no external definition, so a GPU compiler that keeps
// it out of line (clang -O2 for NVIDIA and AMD did, in scripts/gpu_targets.sh, for
// shade_material_vertex, bsdf_sample, shade_material_queue and offset_ray_origin) leaves an
// unresolved symbol.
#ifndef SWELL_FORCE_INLINE_H
#define SWELL_FORCE_INLINE_H
#if defined(__clang__)
#define SWELL_INLINE inline __attribute__((always_inline))
#else
#define SWELL_INLINE inline
#endif
#endif  // SWELL_FORCE_INLINE_H
