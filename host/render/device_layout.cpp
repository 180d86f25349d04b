// Compile-time checks that the host's view of kernels/shared/device_types.h is the layout the
// kernels read: OpenCL C and C++ must agree on every size and offset.
#include <cstddef>

#include "image/image_io.h"
#include "kernels/shared/device_types.h"

namespace swell {

static_assert(sizeof(float) == 4 && sizeof(int) == 4 && sizeof(unsigned int) == 4);

static_assert(sizeof(BvhNode) == 16 * SWELL_BVH_WIDTH, "BvhNode: whole cache lines");
static_assert(offsetof(BvhNode, origin) == 0);
static_assert(offsetof(BvhNode, scale) == 12);
static_assert(offsetof(BvhNode, q) == 24);
static_assert(offsetof(BvhNode, child) == 24 + 6 * SWELL_BVH_WIDTH);
#if SWELL_BVH_WIDTH == 8
static_assert(offsetof(BvhNode, octant_order) == 104);
#endif

static_assert(sizeof(TriangleBlock) == 40 * SWELL_BLOCK_SIZE);
static_assert(offsetof(TriangleBlock, v) == 0);
static_assert(offsetof(TriangleBlock, prim) == 36 * SWELL_BLOCK_SIZE);

static_assert(sizeof(ShadingTriangle) == 64);
static_assert(offsetof(ShadingTriangle, normal) == 48);
static_assert(offsetof(ShadingTriangle, v0) == 0);
static_assert(offsetof(ShadingTriangle, material) == 12);
static_assert(offsetof(ShadingTriangle, v1) == 16);
static_assert(offsetof(ShadingTriangle, light_pdf_area) == 28);
static_assert(offsetof(ShadingTriangle, v2) == 32);

static_assert(offsetof(ShadingTriangle, normals) == 44);
static_assert(offsetof(ShadingTriangle, uvs) == 60);

static_assert(sizeof(Material) == 192);
static_assert(offsetof(Material, diffuse) == 0);
static_assert(offsetof(Material, kind) == 12);
static_assert(offsetof(Material, glossy) == 16);
static_assert(offsetof(Material, alpha) == 28);
static_assert(offsetof(Material, mirror) == 32);
static_assert(offsetof(Material, emissive) == 44);
static_assert(offsetof(Material, glass) == 48);
static_assert(offsetof(Material, ior) == 60);
static_assert(offsetof(Material, emission) == 64);
static_assert(offsetof(Material, glass_alpha) == 76);
static_assert(offsetof(Material, lobe_cdf) == 80);
static_assert(offsetof(Material, diffuse_texture) == 96);
static_assert(offsetof(Material, mr_texture) == 100);
static_assert(offsetof(Material, metallic) == 104);
static_assert(offsetof(Material, transmission) == 108);
static_assert(offsetof(Material, alpha_mode) == 112);
static_assert(offsetof(Material, alpha_factor) == 124);
static_assert(offsetof(Material, normal_texture) == 128);
static_assert(offsetof(Material, bump_scale) == 140);
static_assert(offsetof(Material, emission_texture) == 144);
static_assert(offsetof(Material, metallic_texture) == 156);
static_assert(offsetof(Material, volume) == 160);
static_assert(offsetof(Material, attenuation) == 164);
static_assert(offsetof(Material, unused) == 176);

static_assert(sizeof(TextureDesc) == 64, "TextureDesc: one cache line");
static_assert(offsetof(TextureDesc, offset) == 0);
static_assert(offsetof(TextureDesc, format) == 12);
static_assert(offsetof(TextureDesc, wrap_s) == 16);
static_assert(offsetof(TextureDesc, filter) == 24);
static_assert(offsetof(TextureDesc, texcoord) == 28);
static_assert(offsetof(TextureDesc, transform) == 32);
static_assert(kTexelDecodeEntries == 2 * SWELL_TEXEL_DECODE_LINEAR,
              "texel_decode: 256 sRGB entries, then 256 linear (image_io.h, texel_decode_table)");

static_assert(sizeof(TriangleUVs) == 64);
static_assert(offsetof(TriangleUVs, uv) == 0);
static_assert(offsetof(TriangleUVs, tangents) == 48);
static_assert(offsetof(TriangleUVs, colors) == 52);
static_assert(sizeof(VertexTangents) == 48);
static_assert(offsetof(VertexTangents, t1) == 16);
static_assert(offsetof(VertexTangents, t2) == 32);
static_assert(sizeof(VertexColors) == 48);
static_assert(offsetof(VertexColors, c1) == 16);
static_assert(offsetof(VertexColors, c2) == 32);
static_assert(SWELL_UVS_COLORS_ONLY(0) == -2);
static_assert(SWELL_UVS_COLORS_INDEX(SWELL_UVS_COLORS_ONLY(12345)) == 12345);

static_assert(sizeof(VertexNormals) == 48);
static_assert(offsetof(VertexNormals, n1) == 12);
static_assert(offsetof(VertexNormals, n2) == 24);

static_assert(sizeof(Emitter) == 16);
static_assert(offsetof(Emitter, triangle) == 0);
static_assert(offsetof(Emitter, cdf) == 4);
static_assert(offsetof(Emitter, pdf_select) == 8);
static_assert(offsetof(Emitter, area) == 12);

static_assert(sizeof(DeltaLight) == 48, "DeltaLight: three float4 loads");
static_assert(offsetof(DeltaLight, position) == 0);
static_assert(offsetof(DeltaLight, type) == 12);
static_assert(offsetof(DeltaLight, direction) == 16);
static_assert(offsetof(DeltaLight, angle_scale) == 28);
static_assert(offsetof(DeltaLight, intensity) == 32);
static_assert(offsetof(DeltaLight, angle_offset) == 44);

static_assert(sizeof(FrameConstants) == 192);
static_assert(offsetof(FrameConstants, camera_origin) == 0);
static_assert(offsetof(FrameConstants, width) == 12);
static_assert(offsetof(FrameConstants, camera_top_left) == 16);
static_assert(offsetof(FrameConstants, height) == 28);
static_assert(offsetof(FrameConstants, camera_horizontal) == 32);
static_assert(offsetof(FrameConstants, max_bounces) == 44);
static_assert(offsetof(FrameConstants, camera_vertical) == 48);
static_assert(offsetof(FrameConstants, sampling) == 60);
static_assert(offsetof(FrameConstants, lights) == 64);
static_assert(offsetof(FrameConstants, num_emitters) == 68);
static_assert(offsetof(FrameConstants, roulette_start) == 72);
static_assert(offsetof(FrameConstants, two_sided_lights) == 76);
static_assert(offsetof(FrameConstants, seed) == 80);
static_assert(offsetof(FrameConstants, env_kind) == 84);
static_assert(offsetof(FrameConstants, env_width) == 88);
static_assert(offsetof(FrameConstants, env_height) == 92);
static_assert(offsetof(FrameConstants, env_radiance) == 96);
static_assert(offsetof(FrameConstants, env_select) == 108);
static_assert(offsetof(FrameConstants, env_shadow_length) == 112);
static_assert(offsetof(FrameConstants, env_sampling) == 116);
static_assert(offsetof(FrameConstants, env_offset) == 120);
static_assert(offsetof(FrameConstants, has_textures) == 124);
static_assert(offsetof(FrameConstants, sampler) == 128);
static_assert(offsetof(FrameConstants, log2_spp) == 132);
static_assert(offsetof(FrameConstants, emitter_sampling) == 136);
static_assert(offsetof(FrameConstants, roulette_rule) == 140);
static_assert(offsetof(FrameConstants, emission_lo) == 144);
static_assert(offsetof(FrameConstants, has_emission) == 156);
static_assert(offsetof(FrameConstants, emission_hi) == 160);
static_assert(offsetof(FrameConstants, num_delta_lights) == 172);
static_assert(offsetof(FrameConstants, has_vertex_colors) == 176);

static_assert(SWELL_LEAF_FIRST(SWELL_LEAF_ENTRY(12345, 8)) == 12345);
static_assert(SWELL_LEAF_COUNT(SWELL_LEAF_ENTRY(12345, 8)) == 8);
static_assert(SWELL_LEAF_COUNT(SWELL_LEAF_ENTRY(0, 1)) == 1 && SWELL_LEAF_ENTRY(0, 1) < 0);

}  // namespace swell
