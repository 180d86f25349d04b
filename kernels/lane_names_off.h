// Ends the code begun by lane_names_on.h: the plain names mean the width-1 shading code again,
// and SWELL_LANES is 1. No include guard: it is included wherever wide code ends.
// swell: expanded at every include
#if SWELL_LANES != 1
#undef Vec3
#undef v3
#undef v3_add
#undef v3_sub
#undef v3_mul
#undef v3_scale
#undef v3_dot
#undef v3_neg
#undef v3_select
#undef v3_normalize
#undef v3_max_component
#undef hash_u32
#undef rng_uniform
#undef offset_coordinate
#undef offset_ray_origin
#undef sample_cosine_hemisphere
#undef cosine_hemisphere_pdf
#undef sample_uniform_hemisphere
#undef sample_uniform_triangle
#undef orthonormal_basis
#undef sample_emitter_index
#undef power_heuristic
#undef Hit
#undef PathState
#undef ShadowRay
#undef shade_vertex
#undef SurfacePoint
#undef LightSample
#undef surface_point
#undef add_emission
#undef sample_light
#undef roulette
#undef v3_cross
#undef ggx_d
#undef ggx_g1
#undef ggx_sample_vndf
#undef ggx_vndf_pdf
#undef fresnel_dielectric
#undef reflect_about
#undef refract_through
#undef Lobes
#undef load_lobes
#undef has_smooth_lobe
#undef sample_hemisphere
#undef hemisphere_pdf
#undef ggx_reflection
#undef rough_dielectric
#undef bsdf_eval
#undef bsdf_sample
#undef to_local
#undef to_world
#undef same_side
#undef shade_material_vertex
#endif
#undef SWELL_LANES
#define SWELL_LANES 1
#include "lanes.h"
