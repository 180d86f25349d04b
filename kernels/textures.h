// Texture lookups: bilinear filtering of the texel buffer, and a material's textured diffuse
// colour.
//
// Texels are linear (8-bit files were decoded from sRGB on the host before anything filters
// them, as pbrt does), so filtering averages radiometric values. Texel (i, j) of a width x height
// image covers [i, i + 1) x [j, j + 1) in texel units, with row 0 the image's top row.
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

// The texture of `width` x `height` texels from `offset` at the hit point of barycentrics (b1, b2)
// on a triangle with the TriangleUVs `uvs`: bilinear at the interpolated texture coordinates, which
// repeat in both directions, vt's v = 0 being the image's bottom row.
SWELL_INLINE lane_vec3 texture_at_uv(const SceneView* scene, lane_int uvs, lane_float b1,
                                     lane_float b2, lane_int offset, lane_int width,
                                     lane_int height) {
#define SWELL_UV0(i) scene->uvs[i].uv[0]
#define SWELL_UV1(i) scene->uvs[i].uv[1]
#define SWELL_UV2(i) scene->uvs[i].uv[2]
#define SWELL_UV3(i) scene->uvs[i].uv[3]
#define SWELL_UV4(i) scene->uvs[i].uv[4]
#define SWELL_UV5(i) scene->uvs[i].uv[5]
  lane_float b0 = 1.0f - b1 - b2;
  lane_float u = b0 * lane_gather_float(SWELL_UV0, uvs) + b1 * lane_gather_float(SWELL_UV2, uvs) +
                 b2 * lane_gather_float(SWELL_UV4, uvs);
  lane_float v = b0 * lane_gather_float(SWELL_UV1, uvs) + b1 * lane_gather_float(SWELL_UV3, uvs) +
                 b2 * lane_gather_float(SWELL_UV5, uvs);
#undef SWELL_UV0
#undef SWELL_UV1
#undef SWELL_UV2
#undef SWELL_UV3
#undef SWELL_UV4
#undef SWELL_UV5
  // Repeat: the fractional parts, in [0, 1]; v = 0 is the bottom row, row 0 the top.
  u -= floor(u);
  v -= floor(v);
  return texels_bilinear(scene->texels, offset, width, height, u * lane_convert_float(width),
                         (1.0f - v) * lane_convert_float(height), 1);
}

// The diffuse colour of each lane's material at its hit point (triangle prim, barycentrics b1,
// b2): Material::diffuse, times the material's texture (texture_at_uv) where it has one and the
// triangle has vt (as MTL's map_Kd multiplies Kd).
SWELL_INLINE lane_vec3 diffuse_albedo(__constant const FrameConstants* fc, const SceneView* scene,
                                      lane_int material, lane_int prim, lane_float b1,
                                      lane_float b2, lane_int alive) {
#define SWELL_MAT_DIFFUSE(i) scene->materials[i].diffuse
#define SWELL_MAT_TEX_WIDTH(i) scene->materials[i].texture_width
#define SWELL_TRI_UVS(i) scene->triangles[i].uvs
  lane_vec3 albedo = lane_gather_vec3(SWELL_MAT_DIFFUSE, material);
  if (!fc->has_textures) return albedo;
  lane_int width = lane_gather_int(SWELL_MAT_TEX_WIDTH, material);
  lane_int uvs = lane_gather_int(SWELL_TRI_UVS, prim);
#undef SWELL_MAT_DIFFUSE
#undef SWELL_TRI_UVS
  lane_int textured = alive & (width > 0) & (uvs >= 0);
  if (!lane_any(textured)) return albedo;
  lane_int m = select((lane_int)(0), material, textured);
  uvs = select((lane_int)(0), uvs, textured);
#define SWELL_MAT_TEX_OFFSET(i) scene->materials[i].texture_offset
#define SWELL_MAT_TEX_HEIGHT(i) scene->materials[i].texture_height
  lane_int offset = lane_gather_int(SWELL_MAT_TEX_OFFSET, m);
  width = max(lane_gather_int(SWELL_MAT_TEX_WIDTH, m), (lane_int)(1));
  lane_int height = max(lane_gather_int(SWELL_MAT_TEX_HEIGHT, m), (lane_int)(1));
#undef SWELL_MAT_TEX_OFFSET
#undef SWELL_MAT_TEX_WIDTH
#undef SWELL_MAT_TEX_HEIGHT
  lane_vec3 texel = texture_at_uv(scene, uvs, b1, b2, offset, width, height);
  return v3_select(albedo, v3_mul(albedo, texel), textured);
}
