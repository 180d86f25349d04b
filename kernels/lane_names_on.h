// The names of the shading code at a lane width above 1 (lanes.h): after this header every function
// and struct of the shading headers gets the suffix _lanes, so the width-1 code (the megakernel's,
// with the plain names) and the wide code (the CPU `shade` kernel's) live in one program.
// lane_names_off.h takes the suffixes away again.
//
// Every name a shading header defines must be listed here and in lane_names_off.h. No include
// guard: it is included wherever wide code begins.
// swell: expanded at every include
// vec3.h
#define Vec3 Vec3_lanes
#define v3 v3_lanes
#define v3_add v3_add_lanes
#define v3_sub v3_sub_lanes
#define v3_mul v3_mul_lanes
#define v3_scale v3_scale_lanes
#define v3_dot v3_dot_lanes
#define v3_neg v3_neg_lanes
#define v3_select v3_select_lanes
#define v3_normalize v3_normalize_lanes
#define v3_max_component v3_max_component_lanes
// rng.h
#define hash_u32 hash_u32_lanes
#define rng_uniform rng_uniform_lanes
// geometry.h
#define offset_coordinate offset_coordinate_lanes
#define offset_ray_origin offset_ray_origin_lanes
// sampling.h
#define sample_cosine_hemisphere sample_cosine_hemisphere_lanes
#define cosine_hemisphere_pdf cosine_hemisphere_pdf_lanes
#define sample_uniform_hemisphere sample_uniform_hemisphere_lanes
#define sample_uniform_triangle sample_uniform_triangle_lanes
#define orthonormal_basis orthonormal_basis_lanes
#define sample_emitter_index sample_emitter_index_lanes
#define power_heuristic power_heuristic_lanes
// path_vertex.h
#define Hit Hit_lanes
#define PathState PathState_lanes
#define ShadowRay ShadowRay_lanes
#define shade_vertex shade_vertex_lanes
