// Begins code written at the `shade` kernel's lane width, SWELL_SHADE_LANES (lanes.h): sets
// SWELL_LANES to it and, when it is above 1, gives every function and struct of the shading
// headers the suffix _lanes, so the width-1 code (the megakernel's, with the plain names) and the
// wide code (the CPU `shade` kernel's) live in one program. lane_names_off.h ends it: the plain
// names and width 1 again.
//
// Every name a shading header defines must be listed here and in lane_names_off.h. No include
// guard: it is included wherever wide code begins.
// swell: expanded at every include
#undef SWELL_LANES
#define SWELL_LANES SWELL_SHADE_LANES
#include "lanes.h"
#if SWELL_LANES != 1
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
#define rng_counter_at rng_counter_at_lanes
// sampler.h
#define qmc_reverse_bits qmc_reverse_bits_lanes
#define qmc_sobol_second_reversed qmc_sobol_second_reversed_lanes
#define qmc_laine_karras qmc_laine_karras_lanes
#define qmc_owen_scramble qmc_owen_scramble_lanes
#define qmc_spread_bits qmc_spread_bits_lanes
#define qmc_zsobol_index qmc_zsobol_index_lanes
#define sampler_path_key sampler_path_key_lanes
#define sampler_sobol_index sampler_sobol_index_lanes
#define sampler_sobol_coordinate sampler_sobol_coordinate_lanes
#define sampler_uniform sampler_uniform_lanes
#define sampler_uniform2 sampler_uniform2_lanes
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
#define emitter_remainder emitter_remainder_lanes
#define step_remainder step_remainder_lanes
#define power_heuristic power_heuristic_lanes
// textures.h, environment.h
#define texels_bilinear texels_bilinear_lanes
#define texel_pair texel_pair_lanes
#define texel_rgba texel_rgba_lanes
#define texture_rgba texture_rgba_lanes
#define texture_at_hit texture_at_hit_lanes
#define texture_position texture_position_lanes
#define textured_lanes textured_lanes_lanes
#define material_texel material_texel_lanes
#define vertex_color vertex_color_lanes
#define diffuse_albedo diffuse_albedo_lanes
#define emitted_radiance emitted_radiance_lanes
#define env_atan2 env_atan2_lanes
#define env_direction_to_uv env_direction_to_uv_lanes
#define env_texel_index env_texel_index_lanes
#define environment_radiance environment_radiance_lanes
#define environment_pdf environment_pdf_lanes
#define search_cdf search_cdf_lanes
#define cdf_remainder cdf_remainder_lanes
#define environment_sample environment_sample_lanes
#define add_environment add_environment_lanes
#define shade_escaped_vertex shade_escaped_vertex_lanes
// triangle_light.h
#define arith_acos arith_acos_lanes
#define use_solid_angle use_solid_angle_lanes
#define SphericalTriangle SphericalTriangle_lanes
#define spherical_triangle spherical_triangle_lanes
#define sample_spherical_triangle sample_spherical_triangle_lanes
// path_vertex.h
#define Hit Hit_lanes
#define PathState PathState_lanes
#define ShadowRay ShadowRay_lanes
#define shade_vertex shade_vertex_lanes
#define SurfacePoint SurfacePoint_lanes
#define LightSample LightSample_lanes
#define surface_point surface_point_lanes
#define add_emission add_emission_lanes
#define shading_normal_from_textures shading_normal_from_textures_lanes
#define normal_mapped normal_mapped_lanes
#define bump_mapped bump_mapped_lanes
#define begin_vertex begin_vertex_lanes
#define sample_light sample_light_lanes
#define light_sample_weight light_sample_weight_lanes
#define roulette roulette_lanes
#define roulette_probability roulette_probability_lanes
#define ray_may_find_emission ray_may_find_emission_lanes
#define end_dark_last_rays end_dark_last_rays_lanes
#define path_uniform path_uniform_lanes
#define path_uniform2 path_uniform2_lanes
#define v3_cross v3_cross_lanes
#define ggx_d ggx_d_lanes
#define ggx_g1 ggx_g1_lanes
#define ggx_sample_vndf ggx_sample_vndf_lanes
#define ggx_vndf_pdf ggx_vndf_pdf_lanes
#define fresnel_dielectric fresnel_dielectric_lanes
#define reflect_about reflect_about_lanes
#define refract_through refract_through_lanes
#define MetallicRoughness MetallicRoughness_lanes
#define schlick_weight schlick_weight_lanes
#define ggx_visibility ggx_visibility_lanes
#define mr_strategies mr_strategies_lanes
#define mr_outside_cos mr_outside_cos_lanes
#define mr_eval mr_eval_lanes
#define mr_sample mr_sample_lanes
#define mr_textures mr_textures_lanes
#define transmittance_exp transmittance_exp_lanes
#define mtl_textures mtl_textures_lanes
#define Lobes Lobes_lanes
#define load_lobes load_lobes_lanes
#define has_smooth_lobe has_smooth_lobe_lanes
#define sample_hemisphere sample_hemisphere_lanes
#define hemisphere_pdf hemisphere_pdf_lanes
#define ggx_reflection ggx_reflection_lanes
#define rough_dielectric rough_dielectric_lanes
#define bsdf_eval bsdf_eval_lanes
#define bsdf_sample bsdf_sample_lanes
#define to_local to_local_lanes
#define to_world to_world_lanes
#define same_side same_side_lanes
#define shade_material_vertex shade_material_vertex_lanes
#endif
