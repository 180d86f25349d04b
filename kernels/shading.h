// The shading code (vec3.h, rng.h, sampler.h, geometry.h, sampling.h, textures.h, environment.h,
// triangle_light.h, path_vertex.h), instantiated for one
// path per work-item under the plain names (the megakernel, the camera, the sampling tests) and,
// when SWELL_SHADE_LANES is above 1, once more for SWELL_SHADE_LANES paths per work-item under
// the names of lane_names_on.h (the shade kernels on a CPU). See lanes.h. The lobes of glossy and
// glass materials (microfacet.h, bsdf.h, material_vertex.h) and the metallic-roughness BSDF
// (metallic_roughness.h) are part of it.
//
// After this header, the lane macros of lanes.h are those of width 1.
#ifndef SWELL_SHADING_H
#define SWELL_SHADING_H

#include "bvh_traverse.h"
#include "force_inline.h"
#include "scene_view.h"
#include "shared/device_types.h"

// Paths per work-item of the `shade` kernel: the host sets 8 on CPU devices and 1 on GPUs.
#ifndef SWELL_SHADE_LANES
#define SWELL_SHADE_LANES 1
#endif

// The order of these includes matters (each header uses the ones before it), so it is kept
// out of clang-format's include sorting.
// clang-format off
#define SWELL_LANES 1
#include "lanes.h"
#include "vec3.h"
#include "rng.h"
#include "sampler.h"
#include "geometry.h"
#include "sampling.h"
#include "textures.h"
#include "environment.h"
#include "triangle_light.h"
#include "path_vertex.h"
#include "microfacet.h"
#include "metallic_roughness.h"
#include "bsdf.h"
#include "material_vertex.h"

#if SWELL_SHADE_LANES != 1
#include "lane_names_on.h"
#include "vec3.h"
#include "rng.h"
#include "sampler.h"
#include "geometry.h"
#include "sampling.h"
#include "textures.h"
#include "environment.h"
#include "triangle_light.h"
#include "path_vertex.h"
#include "microfacet.h"
#include "metallic_roughness.h"
#include "bsdf.h"
#include "material_vertex.h"
#include "lane_names_off.h"
#endif
// The traversal's alpha test (bvh_traverse.h declares it), at width 1, after the lookups it uses.
#include "alpha.h"
// clang-format on

#endif  // SWELL_SHADING_H
