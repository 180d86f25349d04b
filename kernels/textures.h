// Texture lookups: the texture table's samplers (wrap modes, filters, transforms) over the texel
// buffer, a triangle's vertex colours, and a material's textured and coloured diffuse colour.
//
// Texels are decoded to linear values before anything filters them (8-bit ones through the
// texel_decode table, texel_rgba), as pbrt does, so filtering averages radiometric values. Texel
// (i, j) of a width x height image covers [i, i + 1) x [j, j + 1) in texel units, with row 0 the
// image's top row.
//
// Written for a lane width (lanes.h); included by shading.h once per width, so no include guard.
// swell: expanded at every include

// The bilinear interpolation at (s, t), in texel units, of the texels of the image that starts at
// `offset`: the four texels whose centres surround the point, weighted by their distance. Columns
// wrap around (repeat); rows wrap when `wrap_rows` is set and are clamped to the first and last row
// otherwise (a lat-long map's poles).
SWELL_INLINE lane_vec3 texels_bilinear(__global const float4* texels, lane_int offset,
                                       lane_int width, lane_int height, lane_float s, lane_float t,
                                       int wrap_rows) {
  lane_float fs = s - 0.5f, ft = t - 0.5f;
  lane_float s0 = floor(fs), t0 = floor(ft);
  lane_float ws = fs - s0, wt = ft - t0;
  lane_int i0 = lane_convert_int(s0), j0 = lane_convert_int(t0);
  lane_int i1 = i0 + 1, j1 = j0 + 1;
  // s and t lie in [0, width] and [0, height], so a neighbour is at most one texel outside.
  i0 = select(i0, width - 1, i0 < 0);
  i1 = select(i1, (lane_int)(0), i1 >= width);
  if (wrap_rows) {
    j0 = select(j0, height - 1, j0 < 0);
    j1 = select(j1, (lane_int)(0), j1 >= height);
  }
  // Clamped in any case, so that even a NaN coordinate reads inside the image.
  const lane_int zero = 0;
  i0 = clamp(i0, zero, width - 1);
  i1 = clamp(i1, zero, width - 1);
  j0 = clamp(j0, zero, height - 1);
  j1 = clamp(j1, zero, height - 1);
#define SWELL_TEXEL(i) texels[i]
  lane_vec3 c00 = lane_gather_xyz(SWELL_TEXEL, offset + j0 * width + i0);
  lane_vec3 c10 = lane_gather_xyz(SWELL_TEXEL, offset + j0 * width + i1);
  lane_vec3 c01 = lane_gather_xyz(SWELL_TEXEL, offset + j1 * width + i0);
  lane_vec3 c11 = lane_gather_xyz(SWELL_TEXEL, offset + j1 * width + i1);
#undef SWELL_TEXEL
  lane_vec3 top = v3_add(v3_scale(c00, 1.0f - ws), v3_scale(c10, ws));
  lane_vec3 bottom = v3_add(v3_scale(c01, 1.0f - ws), v3_scale(c11, ws));
  return v3_add(v3_scale(top, 1.0f - wt), v3_scale(bottom, wt));
}

// One axis of a texture lookup (texture_rgba): `s` in [0, 1] across the image before wrapping
// (any value), `size` texels on the axis, `wrap` a SWELL_WRAP_*, `nearest` whether the filter is
// SWELL_FILTER_NEAREST. Sets the two texels to blend, i0 with weight 1 - *w and i1 with *w; both
// are inside [0, size). Wrapping is done on the coordinate first, so that any value, even an
// infinite or NaN one, reads inside the image with finite weights: repeat keeps the fractional
// part, mirrored repeat folds the period [0, 2) onto [0, 1], clamp-to-edge clamps
// (glTF 2.0, 5.26.1). A bilinear neighbour past an edge is the texel across it for repeat, and the
// edge texel itself for the other two (the mirror image of the edge texel is the edge texel).
SWELL_INLINE void texel_pair(lane_float s, lane_int size, lane_int wrap, lane_int nearest,
                             lane_int* i0, lane_int* i1, lane_float* w) {
  lane_float folded = s - 2.0f * floor(0.5f * s);
  lane_float mirrored = select(folded, 2.0f - folded, folded > 1.0f);
  lane_float wrapped = select(s - floor(s), mirrored, wrap == SWELL_WRAP_MIRRORED_REPEAT);
  wrapped = select(wrapped, s, wrap == SWELL_WRAP_CLAMP_TO_EDGE);
  // Clamps for clamp-to-edge, and takes a NaN (from an infinite or NaN s) to 0: fmax returns the
  // other argument of a NaN.
  wrapped = fmin(fmax(wrapped, 0.0f), 1.0f);
  lane_float x = wrapped * lane_convert_float(size);
  const lane_int zero = 0;
  lane_int last = size - 1;
  // Nearest: the texel that x lies in (x = size, the far edge, reads the last one).
  lane_int in = clamp(lane_convert_int(floor(x)), zero, last);
  // Linear: the texels whose centres surround x, at most one outside the image.
  lane_float f = x - 0.5f;
  lane_float f0 = floor(f);
  lane_int a = lane_convert_int(f0), b = a + 1;
  lane_int repeat = wrap == SWELL_WRAP_REPEAT;
  a = select(a, select(zero, last, repeat), a < 0);
  b = select(b, select(last, zero, repeat), b > last);
  *i0 = select(clamp(a, zero, last), in, nearest);
  *i1 = select(clamp(b, zero, last), in, nearest);
  *w = select(f - f0, (lane_float)(0.0f), nearest);
}

// Texel `i` of each lane's image, in the buffer of its format (TextureDesc::format): float4 in
// `texels` where `is8` is unset, 8-bit codes in `texels8` where it is set (a word per texel, or
// where `grey` is set, a code per texel, four to a word, and the alpha that code too where
// `coverage` is set), decoded through texel_decode from entry `decode_base` (0 for sRGB RGB,
// SWELL_TEXEL_DECODE_LINEAR for linear; alpha is always linear). `any_float` and `any_8bit` say
// whether some lane has each format, so a scene with one kind of texture gathers from one buffer.
// The other buffer's index is 0 in a lane, which is valid (the host keeps one element in an empty
// buffer). The RGB is returned, linear, and the alpha goes to *alpha.
SWELL_INLINE lane_vec3 texel_rgba(const SceneView* scene, lane_int i, lane_int is8, lane_int grey,
                                  lane_int coverage, lane_int decode_base, int any_float,
                                  int any_8bit, lane_float* alpha) {
  lane_vec3 rgb = v3(0.0f, 0.0f, 0.0f);
  lane_float a = 0.0f;
  const lane_int zero = 0;
  if (any_float) {
    lane_int f = select(i, zero, is8);
#define SWELL_TEXEL(k) scene->texels[k]
#define SWELL_TEXEL_ALPHA(k) scene->texels[k].w
    rgb = lane_gather_xyz(SWELL_TEXEL, f);
    a = lane_gather_float(SWELL_TEXEL_ALPHA, f);
#undef SWELL_TEXEL
#undef SWELL_TEXEL_ALPHA
  }
  if (any_8bit) {
#define SWELL_TEXEL8(k) scene->texels8[k]
#define SWELL_DECODE(k) scene->texel_decode[k]
    lane_uint w = lane_gather_uint(SWELL_TEXEL8, select(zero, select(i, i >> 2, grey), is8));
    // A grey texel as the word of its RGBA codes: byte i % 4 of its word, from the low byte.
    lane_uint code = (w >> lane_as_uint((i & 3) << 3)) & 255u;
    w = select(w, code | code << 8 | code << 16 | select((lane_uint)(255u), code, coverage) << 24,
               grey);
    lane_int r = decode_base + lane_as_int(w & 255u);
    lane_int g = decode_base + lane_as_int((w >> 8) & 255u);
    lane_int b = decode_base + lane_as_int((w >> 16) & 255u);
    lane_int al = SWELL_TEXEL_DECODE_LINEAR + lane_as_int(w >> 24);
    lane_vec3 decoded = v3(lane_gather_float(SWELL_DECODE, r), lane_gather_float(SWELL_DECODE, g),
                           lane_gather_float(SWELL_DECODE, b));
    lane_float decoded_alpha = lane_gather_float(SWELL_DECODE, al);
#undef SWELL_TEXEL8
#undef SWELL_DECODE
    rgb = v3_select(rgb, decoded, is8);
    a = select(a, decoded_alpha, is8);
  }
  *alpha = a;
  return rgb;
}

// The RGB of texture `texture` (an index into the texture table) at image position (s, t) (s from
// the left edge, t from the top, [0, 1] across the image), read with its sampler's wrap modes and
// filter; its alpha goes to *alpha. Each lane's `texture` must be a valid index.
SWELL_INLINE lane_vec3 texture_rgba(const SceneView* scene, lane_int texture, lane_float s,
                                    lane_float t, lane_float* alpha) {
#define SWELL_TEX_FIELD(i) scene->textures[i]
#define SWELL_TEX_OFFSET(i) SWELL_TEX_FIELD(i).offset
#define SWELL_TEX_WIDTH(i) SWELL_TEX_FIELD(i).width
#define SWELL_TEX_HEIGHT(i) SWELL_TEX_FIELD(i).height
#define SWELL_TEX_WRAP_S(i) SWELL_TEX_FIELD(i).wrap_s
#define SWELL_TEX_WRAP_T(i) SWELL_TEX_FIELD(i).wrap_t
#define SWELL_TEX_FILTER(i) SWELL_TEX_FIELD(i).filter
#define SWELL_TEX_FORMAT(i) SWELL_TEX_FIELD(i).format
  lane_int offset = lane_gather_int(SWELL_TEX_OFFSET, texture);
  lane_int width = max(lane_gather_int(SWELL_TEX_WIDTH, texture), (lane_int)(1));
  lane_int height = max(lane_gather_int(SWELL_TEX_HEIGHT, texture), (lane_int)(1));
  lane_int wrap_s = lane_gather_int(SWELL_TEX_WRAP_S, texture);
  lane_int wrap_t = lane_gather_int(SWELL_TEX_WRAP_T, texture);
  lane_int nearest = lane_gather_int(SWELL_TEX_FILTER, texture) == SWELL_FILTER_NEAREST;
  lane_int format = lane_gather_int(SWELL_TEX_FORMAT, texture);
#undef SWELL_TEX_FORMAT
#undef SWELL_TEX_FIELD
#undef SWELL_TEX_OFFSET
#undef SWELL_TEX_WIDTH
#undef SWELL_TEX_HEIGHT
#undef SWELL_TEX_WRAP_S
#undef SWELL_TEX_WRAP_T
#undef SWELL_TEX_FILTER
  lane_int i0, i1, j0, j1;
  lane_float ws, wt;
  texel_pair(s, width, wrap_s, nearest, &i0, &i1, &ws);
  texel_pair(t, height, wrap_t, nearest, &j0, &j1, &wt);
  lane_int is8 = format != SWELL_TEXELS_FLOAT4;
  lane_int grey = SWELL_TEXELS_IS_GREY(format), coverage = SWELL_TEXELS_IS_COVERAGE(format);
  lane_int decode_base =
      select((lane_int)(0), (lane_int)(SWELL_TEXEL_DECODE_LINEAR), SWELL_TEXELS_IS_LINEAR(format));
  // A grey image's offset counts words of four texels; its texels are counted from the first.
  lane_int first = select(offset, offset * 4, grey);
  lane_int r0 = first + j0 * width, r1 = first + j1 * width;
  int any_float = lane_any(!is8), any_8bit = lane_any(is8);
  lane_float a00, a10, a01, a11;
#define SWELL_TEXEL_AT(k, a) \
  texel_rgba(scene, k, is8, grey, coverage, decode_base, any_float, any_8bit, a)
  lane_vec3 c00 = SWELL_TEXEL_AT(r0 + i0, &a00);
  lane_vec3 c10 = SWELL_TEXEL_AT(r0 + i1, &a10);
  lane_vec3 c01 = SWELL_TEXEL_AT(r1 + i0, &a01);
  lane_vec3 c11 = SWELL_TEXEL_AT(r1 + i1, &a11);
#undef SWELL_TEXEL_AT
  lane_vec3 top = v3_add(v3_scale(c00, 1.0f - ws), v3_scale(c10, ws));
  lane_vec3 bottom = v3_add(v3_scale(c01, 1.0f - ws), v3_scale(c11, ws));
  *alpha = (1.0f - wt) * (a00 * (1.0f - ws) + a10 * ws) + wt * (a01 * (1.0f - ws) + a11 * ws);
  return v3_add(v3_scale(top, 1.0f - wt), v3_scale(bottom, wt));
}

// The image position (*s, *t) (texture_rgba's) that texture `texture` (an index into the texture
// table, valid in every lane) reads at the hit point of barycentrics (b1, b2) on a triangle with
// the TriangleUVs `uvs` (valid too): the texture coordinates interpolated and mapped to the image
// by the texture's transform (TextureDesc::transform).
SWELL_INLINE void texture_position(const SceneView* scene, lane_int texture, lane_int uvs,
                                   lane_float b1, lane_float b2, lane_float* s, lane_float* t) {
#define SWELL_TEX_SET(i) scene->textures[i].texcoord
  // The first float of the texture's set: set s of TriangleUVs i is at uv[6 s], read through a
  // float pointer with the struct's stride in floats (its uv array comes first).
  lane_int set =
      clamp(lane_gather_int(SWELL_TEX_SET, texture), (lane_int)(0), (lane_int)(SWELL_UV_SETS - 1));
#undef SWELL_TEX_SET
  lane_int base = uvs * (lane_int)(sizeof(TriangleUVs) / sizeof(float)) + set * 6;
#define SWELL_UV(i) ((__global const float*)scene->uvs)[i]
  lane_float b0 = 1.0f - b1 - b2;
  lane_float u = b0 * lane_gather_float(SWELL_UV, base) +
                 b1 * lane_gather_float(SWELL_UV, base + 2) +
                 b2 * lane_gather_float(SWELL_UV, base + 4);
  lane_float v = b0 * lane_gather_float(SWELL_UV, base + 1) +
                 b1 * lane_gather_float(SWELL_UV, base + 3) +
                 b2 * lane_gather_float(SWELL_UV, base + 5);
#undef SWELL_UV
#define SWELL_TEX_M0(i) scene->textures[i].transform[0]
#define SWELL_TEX_M1(i) scene->textures[i].transform[1]
#define SWELL_TEX_M2(i) scene->textures[i].transform[2]
#define SWELL_TEX_M3(i) scene->textures[i].transform[3]
#define SWELL_TEX_M4(i) scene->textures[i].transform[4]
#define SWELL_TEX_M5(i) scene->textures[i].transform[5]
  *s = lane_gather_float(SWELL_TEX_M0, texture) * u + lane_gather_float(SWELL_TEX_M1, texture) * v +
       lane_gather_float(SWELL_TEX_M2, texture);
  *t = lane_gather_float(SWELL_TEX_M3, texture) * u + lane_gather_float(SWELL_TEX_M4, texture) * v +
       lane_gather_float(SWELL_TEX_M5, texture);
#undef SWELL_TEX_M0
#undef SWELL_TEX_M1
#undef SWELL_TEX_M2
#undef SWELL_TEX_M3
#undef SWELL_TEX_M4
#undef SWELL_TEX_M5
}

// Texture `texture` (valid in every lane) at the hit point of barycentrics (b1, b2) on a triangle
// with the TriangleUVs `uvs` (valid too), read by texture_rgba at texture_position. Its alpha goes
// to *alpha.
SWELL_INLINE lane_vec3 texture_at_hit(const SceneView* scene, lane_int texture, lane_int uvs,
                                      lane_float b1, lane_float b2, lane_float* alpha) {
  lane_float s, t;
  texture_position(scene, texture, uvs, b1, b2, &s, &t);
  return texture_rgba(scene, texture, s, t, alpha);
}

// Which lanes read a material texture: alive, with a texture (`texture` >= 0) and a triangle with
// texture coordinates (`uvs` >= 0). The indices of the other lanes are set to 0, a valid entry,
// so that their gathers read inside the buffers (texture_at_hit's contract).
SWELL_INLINE lane_int textured_lanes(lane_int alive, lane_int* texture, lane_int* uvs) {
  lane_int textured = alive & (*texture >= 0) & (*uvs >= 0);
  *texture = select((lane_int)(0), *texture, textured);
  *uvs = select((lane_int)(0), *uvs, textured);
  return textured;
}

// A material's texture `texture` (its index in the texture table, -1: none) at the hit point of
// barycentrics (b1, b2) on a triangle with the TriangleUVs `uvs` (-1: none), in the lanes
// `alive` that have both; *textured says which. The other lanes read (1, 1, 1), so that a factor
// times the texel is the factor itself, bit for bit. Every textured factor (diffuse, emission,
// glossy, roughness, metallic) reads its texture through this.
SWELL_INLINE lane_vec3 material_texel(const SceneView* scene, lane_int texture, lane_int uvs,
                                      lane_float b1, lane_float b2, lane_int alive,
                                      lane_int* textured) {
  *textured = textured_lanes(alive, &texture, &uvs);
  const lane_vec3 none = v3(1.0f, 1.0f, 1.0f);
  if (!lane_any(*textured)) return none;
  lane_float unused_alpha;
  return v3_select(none, texture_at_hit(scene, texture, uvs, b1, b2, &unused_alpha), *textured);
}

// The vertex colour (glTF COLOR_0, linear RGBA) of each lane's triangle `prim` at barycentrics
// (b1, b2), interpolated linearly over the triangle as glTF interpolates every attribute
// (section 3.7.2.1), in the lanes `alive` whose triangle has VertexColors; (1, 1, 1) and alpha 1
// in the others (a triangle without COLOR_0, or with all (1, 1, 1, 1), has none: the colour then
// multiplies nothing, bit for bit). Its alpha goes to *alpha. Each lane's `prim` must be valid.
SWELL_INLINE lane_vec3 vertex_color(const SceneView* scene, lane_int prim, lane_float b1,
                                    lane_float b2, lane_int alive, lane_float* alpha) {
#define SWELL_TRI_UVS(i) scene->triangles[i].uvs
#define SWELL_UV_COLORS(i) scene->uvs[i].colors
  lane_int uvs = lane_gather_int(SWELL_TRI_UVS, prim);
  // A triangle with TriangleUVs finds its colours there; one without holds their index encoded
  // (SWELL_UVS_COLORS_ONLY), or -1: then this is -1 too.
  lane_int colors = SWELL_UVS_COLORS_INDEX(uvs);
  lane_int has_uvs = alive & (uvs >= 0);
  if (lane_any(has_uvs)) {
    lane_int from_uvs = lane_gather_int(SWELL_UV_COLORS, select((lane_int)(0), uvs, has_uvs));
    colors = select(colors, from_uvs, has_uvs);
  }
#undef SWELL_TRI_UVS
#undef SWELL_UV_COLORS
  lane_int colored = alive & (colors >= 0);
  *alpha = 1.0f;
  if (!lane_any(colored)) return v3(1.0f, 1.0f, 1.0f);
  // The three RGBA corners of VertexColors i are float4s 3 i, 3 i + 1 and 3 i + 2 (the struct is
  // three float[4], 16-byte aligned).
  lane_int first = select((lane_int)(0), colors, colored) * 3;
#define SWELL_CORNER(i) ((__global const float4*)scene->vertex_colors)[i]
#define SWELL_CORNER_ALPHA(i) ((__global const float4*)scene->vertex_colors)[i].w
  lane_float b0 = 1.0f - b1 - b2;
  lane_vec3 rgb = v3_add(v3_add(v3_scale(lane_gather_xyz(SWELL_CORNER, first), b0),
                                v3_scale(lane_gather_xyz(SWELL_CORNER, first + 1), b1)),
                         v3_scale(lane_gather_xyz(SWELL_CORNER, first + 2), b2));
  lane_float a = b0 * lane_gather_float(SWELL_CORNER_ALPHA, first) +
                 b1 * lane_gather_float(SWELL_CORNER_ALPHA, first + 1) +
                 b2 * lane_gather_float(SWELL_CORNER_ALPHA, first + 2);
#undef SWELL_CORNER
#undef SWELL_CORNER_ALPHA
  *alpha = select((lane_float)(1.0f), a, colored);
  return v3_select(v3(1.0f, 1.0f, 1.0f), rgb, colored);
}

// The diffuse colour of each lane's material at its hit point (triangle prim, barycentrics b1,
// b2): Material::diffuse, times the material's texture (texture_at_hit) where it has one and the
// triangle has vt (as MTL's map_Kd multiplies Kd), times the triangle's vertex colour where it has
// one (glTF 2.0's base colour: baseColorFactor x baseColorTexture x COLOR_0, section 3.9.2).
SWELL_INLINE lane_vec3 diffuse_albedo(__constant const FrameConstants* fc, const SceneView* scene,
                                      lane_int material, lane_int prim, lane_float b1,
                                      lane_float b2, lane_int alive) {
#define SWELL_MAT_DIFFUSE(i) scene->materials[i].diffuse
#define SWELL_MAT_DIFFUSE_TEXTURE(i) scene->materials[i].diffuse_texture
#define SWELL_TRI_UVS(i) scene->triangles[i].uvs
  lane_vec3 albedo = lane_gather_vec3(SWELL_MAT_DIFFUSE, material);
  if (fc->has_textures) {
    lane_int textured;
    albedo = v3_mul(albedo,
                    material_texel(scene, lane_gather_int(SWELL_MAT_DIFFUSE_TEXTURE, material),
                                   lane_gather_int(SWELL_TRI_UVS, prim), b1, b2, alive, &textured));
  }
#undef SWELL_MAT_DIFFUSE
#undef SWELL_MAT_DIFFUSE_TEXTURE
#undef SWELL_TRI_UVS
  if (fc->has_vertex_colors) {
    lane_float alpha;
    albedo = v3_mul(albedo, vertex_color(scene, prim, b1, b2, alive, &alpha));
  }
  return albedo;
}

// The emitted radiance of each lane's material at the point of barycentrics (b1, b2) on triangle
// `prim`: Material::emission, times its emission texture (glTF emissiveTexture, MTL map_Ke)
// where it has one and the triangle has texture coordinates. Every place that evaluates Le calls
// this (a path that hits the light, light sampling's point on it), so both strategies see the
// same radiance and MIS stays unbiased; their densities do not depend on the texture.
SWELL_INLINE lane_vec3 emitted_radiance(__constant const FrameConstants* fc, const SceneView* scene,
                                        lane_int material, lane_int prim, lane_float b1,
                                        lane_float b2, lane_int alive) {
#define SWELL_MAT_EMISSION_RGB(i) scene->materials[i].emission
#define SWELL_MAT_EMISSION_TEXTURE(i) scene->materials[i].emission_texture
#define SWELL_TRI_UVS(i) scene->triangles[i].uvs
  lane_vec3 emission = lane_gather_vec3(SWELL_MAT_EMISSION_RGB, material);
  if (fc->has_textures) {
    lane_int textured;
    emission = v3_mul(
        emission, material_texel(scene, lane_gather_int(SWELL_MAT_EMISSION_TEXTURE, material),
                                 lane_gather_int(SWELL_TRI_UVS, prim), b1, b2, alive, &textured));
  }
#undef SWELL_MAT_EMISSION_RGB
#undef SWELL_MAT_EMISSION_TEXTURE
#undef SWELL_TRI_UVS
  return emission;
}
