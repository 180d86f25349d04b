// The environment: radiance arriving from infinitely far away in every direction a path escapes
// into, a constant or a lat-long map (FrameConstants::env_*), and how light sampling picks a
// direction towards it.
//
// The lat-long convention (docs/scene-format.md, "Environment light"): direction d, y up, is at
//   u = 0.5 + atan2(d.x, -d.z) / (2 pi),   v = acos(d.y) / pi   (v = 0 the map's top row),
// so a camera looking down -z sees the map's centre column. Inversely, with theta = pi v and
// phi = 2 pi (u - 0.5): d = (sin theta sin phi, cos theta, -sin theta cos phi).
//
// Importance sampling (Pharr, Jakob, Humphreys, PBR 3rd ed., 14.2.4, "Infinite Area Lights"):
// the host builds a piecewise-constant density over the map's texels, proportional to the
// texel's luminance (averaged over the texel as bilinear filtering spreads it, so every direction
// with radiance has density) times sin(theta) at its row, and stores each texel's density p_uv
// (over [0,1]^2) in its .w. Sampling picks a row from the marginal cdf, a texel from the row's
// conditional cdf, and a uniform point in the texel. Since d(omega) = sin(theta) dtheta dphi and
// (theta, phi) = (pi v, 2 pi u - pi), the density per solid angle is
//   p(omega) = p_uv / (2 pi^2 sin theta).
//
// Written for a lane width (lanes.h); included by shading.h once per width, so no include guard.
// swell: expanded at every include

#if SWELL_LANES == 1
#define SWELL_INV_4PI 0.07957747154594766788f
#define SWELL_INV_2PI2 0.05066059182116888572f  // 1 / (2 pi^2)
#endif

// atan2(y, x) from arithmetic only: atan on [0, 1] by Abramowitz and Stegun 4.4.49 (|error| <=
// 2e-8), then the octant. Not the built-in: PoCL's 8-wide atan2 and acos do not round as its scalar
// ones do, and the 8-lane shade kernels must give the megakernel's film bit for bit.
SWELL_INLINE lane_float env_atan2(lane_float y, lane_float x) {
  lane_float ax = fabs(x), ay = fabs(y);
  lane_float hi = fmax(ax, ay);
  lane_float z = select(fmin(ax, ay) / hi, (lane_float)(0.0f), hi == 0.0f);
  lane_float z2 = z * z;
  lane_float p = 0.0028662257f;
  p = p * z2 - 0.0161657367f;
  p = p * z2 + 0.0429096138f;
  p = p * z2 - 0.0752896400f;
  p = p * z2 + 0.1065626393f;
  p = p * z2 - 0.1420889944f;
  p = p * z2 + 0.1999355085f;
  p = p * z2 - 0.3333314528f;
  lane_float a = z + z * z2 * p;
  a = select(a, 0.5f * SWELL_PI - a, ay > ax);
  a = select(a, SWELL_PI - a, x < 0.0f);
  return select(a, -a, y < 0.0f);
}

// The map coordinates (u, v) in [0, 1]^2 of direction d (unit length); acos(y) is
// atan2(sqrt(1 - y^2), y).
SWELL_INLINE void env_direction_to_uv(lane_vec3 d, lane_float* u, lane_float* v) {
  *u = 0.5f + env_atan2(d.x, -d.z) * SWELL_INV_2PI;
  lane_float y = clamp(d.y, -1.0f, 1.0f);
  *v = env_atan2(sqrt(fmax((1.0f - y) * (1.0f + y), 0.0f)), y) * SWELL_INV_PI;
}

// The index, in the texel buffer, of the map texel that (u, v) lies in.
SWELL_INLINE lane_int env_texel_index(__constant const FrameConstants* fc, lane_float u,
                                      lane_float v) {
  lane_int i = clamp(lane_convert_int(u * (float)fc->env_width), 0, fc->env_width - 1);
  lane_int j = clamp(lane_convert_int(v * (float)fc->env_height), 0, fc->env_height - 1);
  return fc->env_offset + j * fc->env_width + i;
}

// The radiance arriving from direction d (unit length).
SWELL_INLINE lane_vec3 environment_radiance(__constant const FrameConstants* fc,
                                            const SceneView* scene, lane_vec3 d) {
  lane_vec3 scale = v3(fc->env_radiance[0], fc->env_radiance[1], fc->env_radiance[2]);
  if (fc->env_kind != SWELL_ENV_MAP) return scale;  // a constant (or 0 with no environment)
  lane_float u, v;
  env_direction_to_uv(d, &u, &v);
  lane_vec3 texel = texels_bilinear(scene->texels, (lane_int)(fc->env_offset),
                                    (lane_int)(fc->env_width), (lane_int)(fc->env_height),
                                    u * (float)fc->env_width, v * (float)fc->env_height, 0);
  return v3_mul(texel, scale);
}

// The solid-angle density with which environment_sample picks direction d.
SWELL_INLINE lane_float environment_pdf(__constant const FrameConstants* fc, const SceneView* scene,
                                        lane_vec3 d) {
  if (fc->env_kind != SWELL_ENV_MAP || fc->env_sampling == SWELL_ENV_SAMPLING_UNIFORM) {
    return SWELL_INV_4PI;
  }
  lane_float u, v;
  env_direction_to_uv(d, &u, &v);
  lane_int texel = env_texel_index(fc, u, v);
#define SWELL_TEXEL_PDF(i) scene->texels[i].w
  lane_float p_uv = lane_gather_float(SWELL_TEXEL_PDF, texel);
#undef SWELL_TEXEL_PDF
  lane_float sin_theta = sqrt(fmax(1.0f - d.y * d.y, 0.0f));
  return select((lane_float)(0.0f), p_uv * SWELL_INV_2PI2 / sin_theta, sin_theta > 0.0f);
}

// The index of the first of the n entries cdf[base .. base + n) that exceeds u (the last is 1),
// by binary search; a lane whose search has ended waits, masked out, for the others.
SWELL_INLINE lane_int search_cdf(__global const float* cdf, lane_int base, int n, lane_float u) {
  lane_int lo = 0, hi = n - 1;
#define SWELL_CDF(i) cdf[i]
  while (lane_any(lo < hi)) {
    lane_int mid = (lo + hi) >> 1;
    lane_int searching = lo < hi;
    lane_int below = lane_gather_float(SWELL_CDF, base + mid) > u;
    hi = select(hi, mid, searching & below);
    lo = select(lo, mid + 1, searching & !below);
  }
#undef SWELL_CDF
  return lo;
}

// Where u falls within entry i of cdf[base ..): (u - cdf[i - 1]) / (cdf[i] - cdf[i - 1]), in [0,
// 1).
SWELL_INLINE lane_float cdf_remainder(__global const float* cdf, lane_int base, lane_int i,
                                      lane_float u) {
#define SWELL_CDF(k) cdf[k]
  lane_float hi = lane_gather_float(SWELL_CDF, base + i);
  lane_float lo = lane_gather_float(SWELL_CDF, base + max(i - 1, 0));
#undef SWELL_CDF
  return step_remainder(u, lo, hi, i == 0);
}

// A direction towards the environment for light sampling, from the random numbers (u1, u2): by
// the texel distribution (see the top of this file), or uniform on the sphere for a constant
// environment and with SWELL_ENV_SAMPLING_UNIFORM. Returns its solid-angle density (0 where the
// direction cannot be used: at a pole of the map).
SWELL_INLINE lane_float environment_sample(__constant const FrameConstants* fc,
                                           const SceneView* scene, lane_float u1, lane_float u2,
                                           lane_vec3* wi) {
  if (fc->env_kind != SWELL_ENV_MAP || fc->env_sampling == SWELL_ENV_SAMPLING_UNIFORM) {
    // Uniform on the sphere: z = cos(theta) uniform in [-1, 1] (Archimedes).
    lane_float z = 1.0f - 2.0f * u1;
    lane_float r = sqrt(fmax(1.0f - z * z, 0.0f));
    *wi = v3(r * cospi(2.0f * u2), r * sinpi(2.0f * u2), z);
    return SWELL_INV_4PI;
  }
  const int w = fc->env_width, h = fc->env_height;
  lane_int row = search_cdf(scene->env_cdf, (lane_int)(0), h, u1);
  lane_int row_base = h + row * w;
  lane_int column = search_cdf(scene->env_cdf, row_base, w, u2);
  lane_float v =
      (lane_convert_float(row) + cdf_remainder(scene->env_cdf, (lane_int)(0), row, u1)) / (float)h;
  lane_float u =
      (lane_convert_float(column) + cdf_remainder(scene->env_cdf, row_base, column, u2)) / (float)w;
  // theta = pi v, phi = 2 pi (u - 0.5), with sinpi/cospi's exact argument reduction.
  lane_float sin_theta = sinpi(v), cos_theta = cospi(v);
  lane_float phi = 2.0f * u - 1.0f;
  *wi = v3(sin_theta * sinpi(phi), cos_theta, -sin_theta * cospi(phi));
#define SWELL_TEXEL_PDF(i) scene->texels[i].w
  lane_float p_uv = lane_gather_float(SWELL_TEXEL_PDF, fc->env_offset + row * w + column);
#undef SWELL_TEXEL_PDF
  return select((lane_float)(0.0f), p_uv * SWELL_INV_2PI2 / sin_theta, sin_theta > 0.0f);
}
