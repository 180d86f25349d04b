// The one definition of every struct that crosses the host/device boundary.
//
// This header is compiled twice: as OpenCL C 1.2 by the kernels and as C++20 by the host
// (host/render/device_layout.cpp checks it with static_asserts). To make both compilers agree on
// the layout without relying on OpenCL vector-type alignment rules, every member is a 4-byte
// scalar (float, int, unsigned int) or an array of them; structs are padded by hand to a multiple
// of 16 bytes so arrays of them can be read with vload4.
#ifndef SWELL_DEVICE_TYPES_H
#define SWELL_DEVICE_TYPES_H

// Width of the BVH: every inner node stores the boxes of up to SWELL_BVH_WIDTH (4 or 8) children,
// laid out so one ray is tested against all of them with one vector operation per slab.
#ifndef SWELL_BVH_WIDTH
#define SWELL_BVH_WIDTH 8
#endif
// Triangles are stored in blocks of SWELL_BLOCK_SIZE (4 or 8), structure-of-arrays, so a leaf
// tests a whole block at once with one vector operation per step.
#ifndef SWELL_BLOCK_SIZE
#define SWELL_BLOCK_SIZE 8
#endif
// Private traversal stack. A node visit pops one entry and pushes at most WIDTH - 1, so a tree
// of depth D needs at most (WIDTH - 1) * D + 1 entries; the builder guarantees
// D <= SWELL_MAX_TREE_DEPTH (host/bvh/bvh_builder.cpp), so the stack cannot overflow.
#define SWELL_MAX_TREE_DEPTH 31
#define SWELL_STACK_SIZE ((SWELL_BVH_WIDTH - 1) * SWELL_MAX_TREE_DEPTH + 1)
// A leaf holds at most this many triangle blocks.
#define SWELL_MAX_LEAF_BLOCKS 8

// How the bounce direction of a non-delta lobe is sampled (--sampling): every such lobe by uniform
// hemisphere directions, every one by cosine-weighted directions, or each by its own distribution
// (diffuse by the cosine, glossy by GGX visible normals: the default). Rough glass always samples
// its microfacet normals, since a hemisphere around the normal cannot reach its transmission.
#define SWELL_SAMPLING_UNIFORM 0
#define SWELL_SAMPLING_COSINE 1
#define SWELL_SAMPLING_BSDF 2

// How light is found (--lights).
#define SWELL_LIGHTS_BSDF 0  // BSDF sampling only: light counts when a bounce ray hits it.
#define SWELL_LIGHTS_NEE 1   // Light sampling only (next-event estimation).
#define SWELL_LIGHTS_MIS 2   // Both, combined by the power heuristic.

// How light sampling draws a direction towards the environment (--environment-sampling): from the
// piecewise-constant distribution of its texels, weighted by sin(theta) (the default), or
// uniformly over the sphere (for the sampling study).
#define SWELL_ENV_SAMPLING_IMPORTANCE 0
#define SWELL_ENV_SAMPLING_UNIFORM 1

// How light sampling draws a direction towards an area light (kernels/triangle_light.h).
#define SWELL_EMITTER_SAMPLING_AREA 0         // a uniform point on the triangle
#define SWELL_EMITTER_SAMPLING_SOLID_ANGLE 1  // uniform over its solid angle, near the light

// Random-number dimensions within one bounce (counter = base + bounce * stride + dimension).
#define SWELL_RNG_CAMERA_X 0
#define SWELL_RNG_CAMERA_Y 1
#define SWELL_RNG_LIGHT_U 0  // also picks the light (kernels/path_vertex.h sample_light)
#define SWELL_RNG_LIGHT_V 1
#define SWELL_RNG_BSDF_U 2
#define SWELL_RNG_BSDF_V 3
#define SWELL_RNG_ROULETTE 4
#define SWELL_RNG_LOBE 5     // which lobe of a material BSDF sampling draws from
#define SWELL_RNG_FRESNEL 6  // glass: reflection or refraction
#define SWELL_RNG_DIMS_PER_BOUNCE 7

// Which numbers a sample draws and how a path uses them, as a version: 2 is light sampling's
// choice from the light's pair and roulette after the hit. A checkpoint records it
// (host/render/checkpoint.cpp), so a render is not resumed from a checkpoint whose samples were
// other numbers, where the result could not be bit-identical to an uninterrupted render. Bump it
// with any such change.
#define SWELL_SAMPLE_NUMBERS_VERSION 2

// A wide BVH node with quantised child boxes (128 bytes, two cache lines, when 8 wide; 64 when 4
// wide). The child boxes are stored in 8-bit steps of a grid over the node: on that axis, child
// c spans [origin + q[2a][c] * scale, origin + q[2a + 1][c] * scale], rounded outwards so the box
// always contains the child (Ylitie, Karras, Laine, "Efficient Incoherent Ray Traversal on GPUs
// Through Compressed Wide BVHs", HPG 2017, use the same power-of-two grid). Traversal is bound by
// the latency of fetching nodes; half the bytes per node is half the cache lines waited for.
typedef struct BvhNode {
  float origin[3];  // the grid's lower corner
  float scale[3];   // grid step per axis, a power of two (so q * scale is exact)
  // q[axis * 2 + 0][c] and q[axis * 2 + 1][c] as bytes, child c in byte c of the row in memory
  // order, stored as unsigned int words so the kernels read a row in one load
  // (SWELL_NODE_Q_LOAD in bvh_traverse.h). Unused children have lower 255 > upper 0, so no ray
  // ever enters them.
  unsigned int q[6][SWELL_BVH_WIDTH / 4];
  // child[c] >= 0: index of an inner node. child[c] < 0: a leaf, encoded by swell_leaf_entry.
  // Unused slots hold 0.
  int child[SWELL_BVH_WIDTH];
#if SWELL_BVH_WIDTH == 8
  // The order in which traversal visits the children, one per octant of the ray direction
  // (octant = x < 0 | (y < 0) << 1 | (z < 0) << 2): eight 3-bit child slots, nearest along the
  // octant's diagonal first, as 24 bits at bit 24 * octant of these 192 bits (bvh_builder.cpp;
  // octant_order in bvh_traverse.h). Closest-hit traversal visits them in this order, and
  // any-hit traversal of rays towards the environment in the reverse order.
  unsigned int octant_order[6];
#endif
} BvhNode;

// A leaf of `count` (1..SWELL_MAX_LEAF_BLOCKS) blocks starting at block `first`, as a negative
// child entry, so the traversal stack holds inner nodes and leaves alike in one int.
#define SWELL_LEAF_ENTRY(first, count) (~(((first) << 3) | ((count)-1)))
#define SWELL_LEAF_FIRST(entry) ((~(entry)) >> 3)
#define SWELL_LEAF_COUNT(entry) (((~(entry)) & 7) + 1)

// A block of triangles, structure-of-arrays (40 * SWELL_BLOCK_SIZE bytes). Unused lanes repeat a
// degenerate triangle (all vertices at the origin) with prim == -1; the intersection test rejects
// them.
typedef struct TriangleBlock {
  float v[3][3][SWELL_BLOCK_SIZE];  // [vertex][axis][lane]
  int prim[SWELL_BLOCK_SIZE];       // index into the ShadingTriangle array, | SWELL_PRIM_CUTOUT
} TriangleBlock;

// Set in TriangleBlock::prim for a triangle of a MASK or BLEND material (Material::alpha_mode):
// traversal tests its alpha before it accepts a hit (kernels/alpha.h). Only set where the
// program is built with SWELL_ALPHA_TEST (the scene has such a material), so the opaque
// traversal never sees it.
#define SWELL_PRIM_CUTOUT 0x40000000

// What shading needs to know about a triangle (64 bytes: one cache line).
typedef struct ShadingTriangle {
  float v0[3];
  int material;
  float v1[3];
  // Probability density, per unit area, with which light sampling picks a point on this
  // triangle: P(select this emitter) / area. Zero for triangles that do not emit.
  float light_pdf_area;
  float v2[3];
  // Index of the triangle's VertexNormals, or -1 for a flat triangle (no vn, or vertex normals
  // equal to the geometric normal): then shading uses the geometric normal.
  int normals;
  // Unit geometric normal, normalize(cross(v1 - v0, v2 - v0)): its side is the front face.
  float normal[3];
  // Index of the triangle's TriangleUVs, or -1: a triangle without a texture (or without vt)
  // has none. A triangle with vertex colours but no TriangleUVs holds
  // SWELL_UVS_COLORS_ONLY(index of its VertexColors) here instead (<= -2).
  int uvs;
} ShadingTriangle;

// ShadingTriangle::uvs of a triangle that has vertex colours (VertexColors) but no TriangleUVs:
// the colours' index, encoded below -1 (as SWELL_DELTA_LIGHT_ENTRY encodes a punctual light in the
// emitter table). So the colours cost no bytes of the 64-byte ShadingTriangle, a triangle that is
// only coloured gets no TriangleUVs (its textures, if any, read nothing: every texture lookup
// tests uvs >= 0), and a triangle with TriangleUVs finds its colours at TriangleUVs::colors.
#define SWELL_UVS_COLORS_ONLY(colors) (-2 - (colors))
#define SWELL_UVS_COLORS_INDEX(uvs) (-2 - (uvs))

// Texture coordinates at a triangle's vertices (OBJ vt; v = 0 the bottom row of the image),
// indexed by ShadingTriangle::uvs (64 bytes): set 0 then set 1 (glTF TEXCOORD_0 and _1), which a
// texture chooses by TextureDesc::texcoord.
#define SWELL_UV_SETS 2
typedef struct TriangleUVs {
  float uv[6 * SWELL_UV_SETS];  // set s: u0, v0, u1, v1, u2, v2 at uv[6 s ...]
  // Index of the triangle's VertexTangents, or -1: only a triangle whose material has a normal
  // map has them (a normal map needs texture coordinates, so they are indexed from here).
  int tangents;
  // Index of the triangle's VertexColors, or -1 (none).
  int colors;
  float pad[2];
} TriangleUVs;

// Tangents at a triangle's vertices for its normal map (48 bytes): xyz the unit tangent (the
// direction of increasing u), w the sign of the bitangent, B = w cross(N, T) (glTF 2.0's TANGENT;
// generated from the texture coordinates where the file has none, host/render/tangents.cpp).
typedef struct VertexTangents {
  float t0[4];
  float t1[4];
  float t2[4];
} VertexTangents;

// glTF 2.0's COLOR_0 at a triangle's vertices, linear RGBA in [0, 1] (48 bytes): its RGB
// multiplies the base colour and its A the coverage (sections 3.7.2.1, 3.9.2). Only a triangle
// whose colours are not all (1, 1, 1, 1) has one, found from ShadingTriangle::uvs
// (SWELL_UVS_COLORS_ONLY, TriangleUVs::colors).
typedef struct VertexColors {
  float c0[4];
  float c1[4];
  float c2[4];
} VertexColors;

// How a texture reads its image (TextureDesc), as glTF 2.0's samplers (section 5.26): wrap_s and
// wrap_t, and the magnification filter (swell filters minified lookups the same way).
#define SWELL_WRAP_REPEAT 0
#define SWELL_WRAP_CLAMP_TO_EDGE 1
#define SWELL_WRAP_MIRRORED_REPEAT 2
#define SWELL_FILTER_LINEAR 0   // bilinear between the four nearest texel centres
#define SWELL_FILTER_NEAREST 1  // the texel the point lies in
// Material::alpha_mode, as glTF 2.0's alphaMode (section 3.9.5).
#define SWELL_ALPHA_OPAQUE 0
#define SWELL_ALPHA_MASK 1
#define SWELL_ALPHA_BLEND 2

// How a texture's texels are stored (TextureDesc::format): float4 in `texels`, or in `texels8`
// either one uint per texel (R | G << 8 | B << 16 | A << 24) or, for a grey image, one code per
// texel, four to a uint (texel k of the image in byte k % 4 of its word k / 4, from the low
// byte), decoded through the table `texel_decode` (kernels/shared/kernel_args.h): entry c the
// linear value of sRGB code c, entry 256 + c that of linear code c. Alpha is always linear
// (host/image/image_io.h, texel_decode_table).
#define SWELL_TEXELS_FLOAT4 0   // linear RGBA floats in the texel buffer (float4 per texel)
#define SWELL_TEXELS_SRGB8 1    // 8-bit codes, RGB sRGB-encoded (colours: base colour, emission)
#define SWELL_TEXELS_LINEAR8 2  // 8-bit codes, RGB linear (data: normals, heights, roughness)
// Grey, R = G = B the code: alpha 1, or (_COVERAGE, a grey mask read as coverage) alpha the
// code too, linear.
#define SWELL_TEXELS_GREY_SRGB8 3
#define SWELL_TEXELS_GREY_LINEAR8 4
#define SWELL_TEXELS_GREY_COVERAGE_SRGB8 5
#define SWELL_TEXELS_GREY_COVERAGE_LINEAR8 6
#define SWELL_TEXELS_IS_GREY(format) ((format) >= SWELL_TEXELS_GREY_SRGB8)
#define SWELL_TEXELS_IS_COVERAGE(format) ((format) >= SWELL_TEXELS_GREY_COVERAGE_SRGB8)
#define SWELL_TEXELS_IS_LINEAR(format)                                          \
  ((format) == SWELL_TEXELS_LINEAR8 || (format) == SWELL_TEXELS_GREY_LINEAR8 || \
   (format) == SWELL_TEXELS_GREY_COVERAGE_LINEAR8)
#define SWELL_TEXEL_DECODE_LINEAR 256  // where texel_decode's linear entries begin

// A texture: an image in the texel buffer and how it is read (64 bytes). Materials name one by its
// index in the texture table (Material::diffuse_texture, ...; -1: none); materials that read one
// image the same way share an entry (host/render/device_scene.cpp). Texel (i, j) of a width x
// height image covers [i, i + 1) x [j, j + 1) in texel units, row 0 the image's top row.
typedef struct TextureDesc {
  int offset;  // the first texel (a grey image's first word), in the buffer of its format
  int width;
  int height;
  int format;    // SWELL_TEXELS_*
  int wrap_s;    // SWELL_WRAP_*, across the columns
  int wrap_t;    // SWELL_WRAP_*, across the rows
  int filter;    // SWELL_FILTER_*
  int texcoord;  // which of the triangle's texture-coordinate sets it reads (0 or 1, TriangleUVs)
  // The image position (s, t) that texture coordinates (u, v) read, s from the image's left edge
  // and t from its top edge, both in [0, 1] across the image: s = m[0] u + m[1] v + m[2],
  // t = m[3] u + m[4] v + m[5]. Triangle coordinates are OBJ's (v = 0 the bottom row), so the
  // plain mapping is s = u, t = 1 - v; KHR_texture_transform composes onto it.
  float transform[6];
  float pad[2];
} TextureDesc;

// The kinds of material, the one list of them: each has a shading kernel, shade_<name>
// (kernels/shade.cl), and a wavefront queue that intersect_sorted fills with the paths whose ray
// hit a material of the kind (kernels/intersect_sorted.cl). K(A, NAME, name, vertex) for each,
// with A passed through: SWELL_KIND_NAME is its value in Material::kind, and `vertex` the device
// function that shades its paths (kernels/kinds.h). Everything that has one entry per kind follows
// from this list: the SWELL_KIND_* values, intersect_sorted's queue arguments and its choice of
// queue, the host's queue buffers (PathBuffers), shading stages and throughput-table rows.
//   DIFFUSE  only a diffuse lobe (and emission): shade_vertex (kernels/path_vertex.h)
//   GLOSSY   a glossy or mirror lobe, with or without diffuse; GLASS  a glass lobe: both with
//            shade_material_vertex (kernels/material_vertex.h), which shades any mix of lobes
//   METALLIC_ROUGHNESS  the glTF 2.0 metallic-roughness BSDF (kernels/metallic_roughness.h), also
//            with shade_material_vertex
// Which kind a material is: device_material (host/render/device_scene.cpp).
#define SWELL_MATERIAL_KINDS(K, A)            \
  K(A, DIFFUSE, diffuse, shade_vertex)        \
  K(A, GLOSSY, glossy, shade_material_vertex) \
  K(A, GLASS, glass, shade_material_vertex)   \
  K(A, METALLIC_ROUGHNESS, metallic_roughness, shade_material_vertex)
// The material kinds, then one that is not a material: the ray escaped the scene (shade_escaped
// adds the environment), or it escaped and there is no environment (then it goes to the diffuse
// queue, whose kernel ends the path).
#define SWELL_ALL_KINDS(K, A) \
  SWELL_MATERIAL_KINDS(K, A) K(A, ESCAPED, escaped, shade_escaped_vertex)
#define SWELL_KIND_VALUE_(A, NAME, name, vertex) SWELL_KIND_##NAME,
enum SwellKind {
  SWELL_ALL_KINDS(SWELL_KIND_VALUE_, ~) SWELL_NUM_KINDS,
  // The most queues one kernel appends to (intersect_sorted: one per kind); sizes the appends'
  // scratch.
  SWELL_MAX_QUEUES = SWELL_NUM_KINDS
};
#undef SWELL_KIND_VALUE_

// The lobes of a material, in the order of Material::lobe_cdf.
#define SWELL_LOBE_DIFFUSE 0
#define SWELL_LOBE_GLOSSY 1
#define SWELL_LOBE_MIRROR 2
#define SWELL_LOBE_GLASS 3

// A material: a sum of optional lobes (host/scene/scene.h, docs/materials-and-textures.md); a lobe
// with a zero colour is absent (192 bytes: three cache lines). A SWELL_KIND_METALLIC_ROUGHNESS
// material has no lobes (every colour but `diffuse` and `emission` is zero, lobe_cdf too):
// `diffuse` is its base colour (times the texture), `alpha` its roughness^2, `ior` its index, with
// `metallic`, `transmission` and the metallic-roughness texture below
// (kernels/metallic_roughness.h).
typedef struct Material {
  float diffuse[3];   // Lambertian reflectance rho: the BRDF is rho / pi
  int kind;           // SWELL_KIND_*
  float glossy[3];    // GGX reflection colour (no Fresnel: the colour scales the lobe)
  float alpha;        // GGX alpha = roughness^2 of the glossy lobe
  float mirror[3];    // perfect specular reflection colour
  int emissive;       // non-zero when emission is non-zero
  float glass[3];     // dielectric colour: scales reflection and transmission
  float ior;          // glass index of refraction (inside over outside)
  float emission[3];  // emitted radiance Le (W sr^-1 m^-2 per channel)
  float glass_alpha;  // rough glass GGX alpha = glass_roughness^2; 0: smooth
  // P(BSDF sampling picks lobe <= i), i in SWELL_LOBE_* order, by the lobes' estimated albedo
  // (their colours' mean); the last entry is 1 (0 in every entry: no lobe, the material is black).
  float lobe_cdf[4];
  // Textures are indices into the texture table (TextureDesc), -1 for none.
  int diffuse_texture;  // multiplies `diffuse` (MTL map_Kd, glTF baseColorTexture)
  // metallic-roughness: the texture whose B multiplies `metallic` and whose G multiplies the
  // roughness (so G^2 multiplies `alpha`), of linear texels (glTF metallicRoughnessTexture)
  int mr_texture;
  float metallic;  // metallic-roughness: metallicFactor in [0, 1]
  // metallic-roughness: KHR_materials_transmission's transmissionFactor in [0, 1] (thin-walled)
  float transmission;
  // Coverage (glTF alphaMode, MTL map_d): SWELL_ALPHA_OPAQUE ignores it; MASK keeps the surface
  // where alpha >= alpha_cutoff; BLEND lets a ray pass with probability 1 - alpha. alpha is
  // alpha_factor times the .w of alpha_texture where there is one.
  int alpha_mode;
  float alpha_cutoff;
  int alpha_texture;
  float alpha_factor;
  // Shading normals from a texture: a tangent-space normal map (normal_texture, its XY scaled by
  // normal_scale), or a height map (bump_texture, heights scaled by bump_scale).
  int normal_texture;
  float normal_scale;
  int bump_texture;
  float bump_scale;
  int emission_texture;   // multiplies `emission` (glTF emissiveTexture, MTL map_Ke)
  int glossy_texture;     // multiplies `glossy` (MTL map_Ks)
  int roughness_texture;  // MTL map_Pr: its R multiplies the roughness
  int metallic_texture;   // MTL map_Pm: its R multiplies `metallic`
  // metallic-roughness with KHR_materials_volume (thickness > 0) and transmission > 0: non-zero
  // when the mesh is a closed volume (the transmission refracts with `ior`); 0: thin-walled.
  int volume;
  // Of a volume: Beer-Lambert's attenuation coefficient per unit length, -ln(attenuationColor) /
  // attenuationDistance (0: no absorption), applied over the distance a path travels inside.
  float attenuation[3];
  int unused[4];  // free for the next material properties
} Material;

// Shading normals of a triangle with vertex normals (OBJ vn), indexed by
// ShadingTriangle::normals (48 bytes).
typedef struct VertexNormals {
  float n0[3];
  float n1[3];
  float n2[3];
  float pad[3];
} VertexNormals;

// One emissive triangle in the light-sampling table (16 bytes).
typedef struct Emitter {
  int triangle;      // index into the ShadingTriangle array
  float cdf;         // P(select an emitter with index <= this one); the last entry is 1
  float pdf_select;  // P(select this emitter), proportional to its power
  float area;
} Emitter;

// A light-sampling table entry with triangle < 0 is a punctual light: DeltaLight
// SWELL_DELTA_LIGHT_INDEX(triangle) (host/render/device_scene.cpp appends them after the
// emissive triangles, by power like them).
#define SWELL_DELTA_LIGHT_ENTRY(index) (-1 - (index))
#define SWELL_DELTA_LIGHT_INDEX(triangle) (-1 - (triangle))

// The kinds of punctual light (DeltaLight::type; host/scene/scene.h PunctualLight).
#define SWELL_DELTA_POINT 0
#define SWELL_DELTA_SPOT 1
#define SWELL_DELTA_DIRECTIONAL 2

// A punctual (delta) light: reached by light sampling only, never by a BSDF ray, so never
// weighed by MIS (kernels/path_vertex.h sample_light; 48 bytes).
typedef struct DeltaLight {
  float position[3];   // point, spot
  int type;            // SWELL_DELTA_*
  float direction[3];  // spot, directional: unit, the way the light travels
  // Spot: KHR_lights_punctual's falloff clamp(cos_axis * angle_scale + angle_offset, 0, 1)^2,
  // angle_scale = 1 / max(1e-3, cos inner - cos outer), angle_offset = -cos outer * angle_scale.
  // Point and directional: scale 0, offset 1 (no falloff).
  float angle_scale;
  float intensity[3];  // W/sr (point, spot); irradiance W/m^2 (directional)
  float angle_offset;
} DeltaLight;

// Which numbers the random dimensions of a path draw// Which numbers the random dimensions of a
// path draw (--sampler; kernels/sampler.h): independent hashes, a padded Owen-scrambled Sobol
// sequence per pixel, or the Z-order (screen-space) Sobol.
#define SWELL_SAMPLER_INDEPENDENT 0
#define SWELL_SAMPLER_SOBOL 1
#define SWELL_SAMPLER_ZSOBOL 2

// Russian roulette's survival probability (--roulette; kernels/path_vertex.h roulette()).
#define SWELL_ROULETTE_SQRT 0        // min(1, sqrt(max throughput)), as Cycles (the default)
#define SWELL_ROULETTE_THROUGHPUT 1  // min(1, max throughput), as pbrt-v3

// Everything a frame's kernels read that does not change during the frame (192 bytes).
typedef struct FrameConstants {
  // Pinhole camera: the ray through image position (sx, sy) in [0,1]^2 (sy down) has direction
  // normalize(top_left + sx * horizontal - sy * vertical).
  float camera_origin[3];
  int width;
  float camera_top_left[3];
  int height;
  float camera_horizontal[3];
  int max_bounces;  // Cycles' meaning: 0 is direct lighting only
  float camera_vertical[3];
  int sampling;  // SWELL_SAMPLING_*
  int lights;    // SWELL_LIGHTS_*
  int num_emitters;
  int roulette_start;  // first bounce at which Russian roulette may end a path
  int two_sided_lights;
  unsigned int seed;
  // The environment (kernels/environment.h): what escaped paths see.
  int env_kind;   // SWELL_ENV_*
  int env_width;  // SWELL_ENV_MAP: the lat-long map's texels, from env_offset in the texel buffer
  int env_height;
  // SWELL_ENV_CONSTANT: the radiance (times strength); SWELL_ENV_MAP: the strength, which scales
  // every texel.
  float env_radiance[3];
  // P(light sampling picks the environment rather than an area light), by power.
  float env_select;
  // Shadow rays towards the environment end this far from their origin: outside the scene.
  float env_shadow_length;
  int env_sampling;  // SWELL_ENV_SAMPLING_*
  int env_offset;
  int has_textures;      // some material has a texture: shading looks them up
  int sampler;           // SWELL_SAMPLER_*
  int log2_spp;          // ceil(log2(spp)): zsobol's sample index space per pixel is 2^log2_spp
  int emitter_sampling;  // SWELL_EMITTER_SAMPLING_*
  int roulette_rule;     // SWELL_ROULETTE_*
  // A box around every emissive triangle, padded so that any ray whose closest hit is one of them
  // enters it (its test, ray_may_find_emission, is conservative too); has_emission 0: nothing
  // emits, and the box is empty. A path whose ray is traced only for the emission it finds ends
  // without tracing it when the ray misses the box (path_vertex.h, end_dark_last_rays).
  float emission_lo[3];
  int has_emission;
  float emission_hi[3];
  // Of the num_emitters entries of the light-sampling table, how many are punctual lights
  // (DeltaLight): 0 lets light sampling skip their code.
  int num_delta_lights;
  // Some triangle has vertex colours (VertexColors): shading looks them up.
  int has_vertex_colors;
  int pad[3];
} FrameConstants;

// What escaped paths see (FrameConstants::env_kind).
#define SWELL_ENV_NONE 0      // black: the path ends
#define SWELL_ENV_CONSTANT 1  // the same radiance from every direction
#define SWELL_ENV_MAP 2       // a lat-long map, importance-sampled

// Counters the kernels update on the device (one per frame, read back at the end).
#define SWELL_COUNTER_NONFINITE 0    // samples dropped by accumulate because they were NaN or inf
#define SWELL_COUNTER_FINISH_RAYS 1  // rays traced by finish_paths (read and reset every batch)
#define SWELL_NUM_COUNTERS 4

#endif  // SWELL_DEVICE_TYPES_H
