// The device side of the material kinds (SWELL_MATERIAL_KINDS, kernels/shared/device_types.h):
// the call of a kind's vertex function and the choice of a kind's queue, generated from the list.
#ifndef SWELL_KINDS_H
#define SWELL_KINDS_H

#include "macros.h"
#include "shared/device_types.h"

// The vertex function that shades any mix of lobes, and so every kind that names it: the one call
// that SWELL_SHADE_BY_KIND makes for all of them. Each kind that names another function gets a call
// of its own. Where the kind varies from path to path (the megakernel), a work-group whose paths
// have several kinds runs each call it reaches, so a function is called in one place only.
#define SWELL_GENERAL_VERTEX shade_material_vertex
// SWELL_VERTEX_IS_GENERAL_<vertex> is "~, 1" for the general function, and does not exist for any
// other: the second item of "SWELL_VERTEX_IS_GENERAL_<vertex>, 0" is then 1 or 0.
#define SWELL_VERTEX_IS_GENERAL_shade_material_vertex ~, 1
#define SWELL_SECOND_(a, b, ...) b
#define SWELL_SECOND(...) SWELL_SECOND_(__VA_ARGS__)
#define SWELL_KEEP_UNLESS_0(x) x
#define SWELL_KEEP_UNLESS_1(x)
#define SWELL_VERTEX_ARM_(args, NAME, name, vertex)                                   \
  SWELL_CAT(SWELL_KEEP_UNLESS_, SWELL_SECOND(SWELL_VERTEX_IS_GENERAL_##vertex, 0, ~)) \
  (kind == SWELL_KIND_##NAME ? vertex args :)

// The shading of a path vertex by the vertex function of the path's material kind, `kind` (a
// variable in scope), with the arguments `args`, in parentheses, that every vertex function takes:
// (fc, scene, bounce, alive, hit, p, shadow ray, has_shadow). Where `kind` is a constant, only its
// call is compiled.
#define SWELL_SHADE_BY_KIND(args) \
  (SWELL_MATERIAL_KINDS(SWELL_VERTEX_ARM_, args) SWELL_GENERAL_VERTEX args)

// The queue argument (SWELL_PARAM_kind_queues, kernel_args.h) of the kind `kind`: a material
// kind's, else the escaped rays'.
#define SWELL_QUEUE_OF_(A, NAME, name, vertex) kind == SWELL_KIND_##NAME ? name##_queue:
#define SWELL_QUEUE_OF_KIND (SWELL_MATERIAL_KINDS(SWELL_QUEUE_OF_, ~) escaped_queue)

#endif  // SWELL_KINDS_H
