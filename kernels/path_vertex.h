// What happens at one path vertex of a diffuse material: emission, light sampling, the diffuse
// bounce, Russian roulette; and the pieces of it that every material shares (surface_point,
// add_emission, sample_light, roulette), which material_vertex.h reuses at width 1 for glossy,
// mirror and glass materials.
//
// shade_vertex() is the one implementation of diffuse light transport; the wavefront
// `shade_diffuse` kernel (shade.cl) loads the paths of its lanes from their slots, calls
// it and stores them back, and the megakernel (megakernel.cl) calls it in a loop for one path. So
// both integrators compute the same estimator.
//
// The estimator (Veach 1997; Pharr, Jakob, Humphreys, PBR 3rd ed., ch. 14): at each vertex x with
// Lambertian BRDF f = rho / pi,
//   - emission Le seen along the path is added, weighted by throughput and, after a BSDF-sampled
//     bounce, by the MIS weight of BSDF sampling against light sampling;
//   - light sampling picks an emitter (probability proportional to power) and a uniform point y on
//     it; the contribution throughput * f * Le * cos_x * w_light / p_light, with the solid-angle
//     density p_light = P(emitter) / area * |x - y|^2 / cos_y, goes into a shadow ray that adds it
//     if x and y see each other;
//   - the bounce direction is drawn with p = cos/pi (then f cos / p = rho) or p = 1/(2 pi) (then
//     f cos / p = 2 rho cos), and throughput is multiplied by that weight.
//
// Shading normals (interpolated OBJ vn) orient the BSDF; the geometric normal decides the side:
// a direction is only used when both normals put it on the same side, so a shading normal can
// neither let light through a surface nor add energy (cosine sampling around it gives weight rho,
// and the directions it loses below the geometric surface only remove energy).
//
// Written for a lane width (lanes.h): at width N, shade_vertex shades the N paths of a work-item
// at once, and each per-path decision is a lane mask. shading.h includes this header once per
// width, so it has no include guard.
// swell: expanded at every include
#if SWELL_LANES != 1
// The hits of a work-item's paths, one lane each (Hit in bvh_traverse.h is one path's).
typedef struct Hit {
  lane_float t;
  lane_float b1, b2;
  lane_int prim;
} Hit;
#endif

// The state a path carries from one vertex to the next.
typedef struct PathState {
  lane_vec3 origin;     // ray leaving the current vertex
  lane_vec3 direction;  // unit length
  lane_vec3 throughput;
  lane_vec3 radiance;  // radiance gathered so far
  // Solid-angle pdf of the bounce that made this ray, for MIS at the emitter it hits; 0 for a
  // camera ray or a delta (mirror, smooth glass) bounce, whose emission always counts in full.
  lane_float bsdf_pdf;
  lane_float rays;  // rays this path has traced (closest and shadow), for the throughput report
  // Which sample of which pixel this path is: its random numbers are path_uniform's.
  lane_uint pixel_id;  // sampler_pixel_id of its pixel (sampler.h)
  lane_uint sample;    // index within the pixel
  // Mask: the ray can only add light by escaping to the environment (end_dark_last_rays), so
  // intersect_sorted asks only whether anything blocks it.
  lane_int escape_only;
} PathState;

// The number in [0, 1) that dimension `dimension` (SWELL_RNG_*) of `bounce` draws for path p, by
// the frame's sampler (sampler.h).
SWELL_INLINE lane_float path_uniform(__constant const FrameConstants* fc, const PathState* p,
                                     lane_int bounce, int dimension) {
  return sampler_uniform(fc, p->pixel_id, p->sample, bounce, dimension);
}

// Both numbers of the 2D pair whose first dimension is `first` (sampler_uniform2).
SWELL_INLINE void path_uniform2(__constant const FrameConstants* fc, const PathState* p,
                                lane_int bounce, int first, lane_float* u, lane_float* v) {
  sampler_uniform2(fc, p->pixel_id, p->sample, bounce, first, u, v);
}

// A shadow ray from a vertex to a point on a light, with what it adds if nothing blocks it.
typedef struct ShadowRay {
  lane_vec3 origin;
  lane_vec3 direction;  // not normalised: origin + direction is the (offset) point on the light
  lane_vec3 contribution;
  // 1 for a ray towards the environment, whose traversal pops the farthest child first, else 0
  // (intersect_any, bvh_traverse.h).
  lane_float far_first;
} ShadowRay;

// The surface point a path's ray hit.
typedef struct SurfacePoint {
  lane_vec3 x;      // position, from the barycentrics (more accurate than origin + t * dir)
  lane_vec3 n;      // unit geometric normal on the side the ray arrived from
  lane_vec3 ns;     // unit shading normal on that side (n where the triangle is flat)
  lane_int smooth;  // mask: ns comes from vertex normals or a texture and may differ from n
  // Mask: ns is the negated normal of the surface's own orientation (the interpolated vertex
  // normal, or the geometric one where there is none), because the ray arrived from its back;
  // a tangent frame (normal maps) is built on that orientation.
  lane_int flipped;
  lane_float cos_out;  // -dot(geometric normal, ray direction): > 0 on the front face
  lane_int material;
} SurfacePoint;

// Per-lane reads of the scene arrays (lane_gather_*), for functions with a SceneView* scene.
#define SWELL_TRI_V0(i) scene->triangles[i].v0
#define SWELL_TRI_V1(i) scene->triangles[i].v1
#define SWELL_TRI_V2(i) scene->triangles[i].v2
#define SWELL_TRI_NORMAL(i) scene->triangles[i].normal
#define SWELL_TRI_NORMALS(i) scene->triangles[i].normals
#define SWELL_TRI_MATERIAL(i) scene->triangles[i].material
#define SWELL_TRI_LIGHT_PDF(i) scene->triangles[i].light_pdf_area
#define SWELL_VN_N0(i) scene->normals[i].n0
#define SWELL_VN_N1(i) scene->normals[i].n1
#define SWELL_VN_N2(i) scene->normals[i].n2
#define SWELL_MAT_EMISSIVE(i) scene->materials[i].emissive
#define SWELL_EMITTER_TRIANGLE(i) scene->emitters[i].triangle
#define SWELL_EMITTER_PDF(i) scene->emitters[i].pdf_select
#define SWELL_EMITTER_AREA(i) scene->emitters[i].area
#define SWELL_DELTA_POSITION(i) scene->delta_lights[i].position
#define SWELL_DELTA_TYPE(i) scene->delta_lights[i].type
#define SWELL_DELTA_DIRECTION(i) scene->delta_lights[i].direction
#define SWELL_DELTA_ANGLE_SCALE(i) scene->delta_lights[i].angle_scale
#define SWELL_DELTA_INTENSITY(i) scene->delta_lights[i].intensity
#define SWELL_DELTA_ANGLE_OFFSET(i) scene->delta_lights[i].angle_offset

// The point where the ray `direction` hit triangle `prim` (a valid index in every lane) at
// barycentrics (b1, b2). Vertex normals are read only in the lanes of `alive` whose triangle has
// them. A shading normal that faces away from the viewer (which interpolation allows near a
// silhouette) is replaced by the geometric normal, so the viewer is always above it.
SWELL_INLINE SurfacePoint surface_point(const SceneView* scene, lane_int prim, lane_float b1,
                                        lane_float b2, lane_vec3 direction, lane_int alive) {
  SurfacePoint sp;
  lane_vec3 v0 = lane_gather_vec3(SWELL_TRI_V0, prim);
  lane_vec3 v1 = lane_gather_vec3(SWELL_TRI_V1, prim);
  lane_vec3 v2 = lane_gather_vec3(SWELL_TRI_V2, prim);
  lane_vec3 ng = lane_gather_vec3(SWELL_TRI_NORMAL, prim);
  sp.cos_out = -v3_dot(ng, direction);
  sp.material = lane_gather_int(SWELL_TRI_MATERIAL, prim);
  lane_float b0 = 1.0f - b1 - b2;
  sp.x = v3_add(v3_add(v3_scale(v0, b0), v3_scale(v1, b1)), v3_scale(v2, b2));
  sp.n = v3_select(v3_neg(ng), ng, sp.cos_out > 0.0f);
  sp.ns = sp.n;
  sp.flipped = !(sp.cos_out > 0.0f);
  lane_int normals = lane_gather_int(SWELL_TRI_NORMALS, prim);
  sp.smooth = alive & (normals >= 0);
  if (lane_any(sp.smooth)) {
    lane_int vn = select((lane_int)(0), normals, sp.smooth);
    lane_vec3 interpolated = v3_add(v3_add(v3_scale(lane_gather_vec3(SWELL_VN_N0, vn), b0),
                                           v3_scale(lane_gather_vec3(SWELL_VN_N1, vn), b1)),
                                    v3_scale(lane_gather_vec3(SWELL_VN_N2, vn), b2));
    lane_float len2 = v3_dot(interpolated, interpolated);
    lane_vec3 ns = v3_scale(interpolated, 1.0f / sqrt(fmax(len2, 1e-30f)));
    lane_int behind = v3_dot(ns, sp.n) < 0.0f;
    ns = v3_select(ns, v3_neg(ns), behind);  // on the side the ray came from
    sp.smooth &= (len2 > 0.0f) & (-v3_dot(ns, direction) > 0.0f);
    sp.ns = v3_select(sp.n, ns, sp.smooth);
    sp.flipped = select(sp.flipped, behind, sp.smooth);
  }
  return sp;
}

// Adds the emission the ray of each path in `alive` found at sp to p->radiance. A camera ray or a
// delta bounce (bsdf_pdf == 0) always counts it fully; after another bounce, light sampling may
// have counted this light already, so the path weighs it by MIS (or not at all with NEE only).
SWELL_INLINE void add_emission(__constant const FrameConstants* fc, const SceneView* scene, Hit hit,
                               lane_int prim, const SurfacePoint* sp, lane_int alive,
                               PathState* p) {
  lane_int sees_emission = alive & (lane_gather_int(SWELL_MAT_EMISSIVE, sp->material) != 0) &
                           (fc->two_sided_lights ? lane_true : sp->cos_out > 0.0f);
  if (!lane_any(sees_emission)) return;
  lane_float weight = 1.0f;
  lane_int bounced = p->bsdf_pdf > 0.0f;
  if (fc->lights == SWELL_LIGHTS_NEE) {
    weight = select(weight, (lane_float)(0.0f), bounced);
  } else if (fc->lights == SWELL_LIGHTS_MIS) {
    // The density with which light sampling from the ray's origin would have drawn this ray.
    lane_float pdf_area = lane_gather_float(SWELL_TRI_LIGHT_PDF, prim);  // P(emitter) / area
    lane_float light_pdf = pdf_area * hit.t * hit.t / fabs(sp->cos_out);
    lane_vec3 v0 = lane_gather_vec3(SWELL_TRI_V0, prim);
    lane_vec3 v1 = lane_gather_vec3(SWELL_TRI_V1, prim);
    lane_vec3 v2 = lane_gather_vec3(SWELL_TRI_V2, prim);
    // The ray's origin, from the hit: the shade kernels do not load p->origin.
    lane_vec3 origin = v3_sub(sp->x, v3_scale(p->direction, hit.t));
    lane_int by_solid_angle =
        sees_emission & bounced &
        use_solid_angle(fc, origin, v0, v1, v2, lane_gather_vec3(SWELL_TRI_NORMAL, prim));
    if (lane_any(by_solid_angle)) {
      SphericalTriangle st = spherical_triangle(origin, v0, v1, v2);
      lane_vec3 twice_area = v3_cross(v3_sub(v1, v0), v3_sub(v2, v0));
      lane_float area = 0.5f * sqrt(v3_dot(twice_area, twice_area));
      light_pdf = select(light_pdf, pdf_area * area / st.solid_angle, by_solid_angle);
    }
    weight = select(weight, power_heuristic(p->bsdf_pdf, light_pdf), bounced);
  }
  lane_vec3 emitted =
      v3_mul(v3_scale(p->throughput, weight),
             emitted_radiance(fc, scene, sp->material, prim, hit.b1, hit.b2, sees_emission));
  p->radiance = v3_select(p->radiance, v3_add(p->radiance, emitted), sees_emission);
}

// Adds to p->radiance what the ray of each path in `escaped` sees of the environment (it left
// the scene). As add_emission: a camera ray or a delta bounce counts it fully; after another
// bounce, light sampling may have picked the same direction, so the path weighs it by MIS against
// the density with which light sampling would have (or not at all with NEE only).
SWELL_INLINE void add_environment(__constant const FrameConstants* fc, const SceneView* scene,
                                  lane_int escaped, PathState* p) {
  if (fc->env_kind == SWELL_ENV_NONE || !lane_any(escaped)) return;
  lane_float weight = 1.0f;
  lane_int bounced = p->bsdf_pdf > 0.0f;
  if (fc->lights == SWELL_LIGHTS_NEE) {
    weight = select(weight, (lane_float)(0.0f), bounced);
  } else if (fc->lights == SWELL_LIGHTS_MIS) {
    lane_float light_pdf = fc->env_select * environment_pdf(fc, scene, p->direction);
    weight = select(weight, power_heuristic(p->bsdf_pdf, light_pdf), bounced);
  }
  lane_vec3 seen =
      v3_mul(v3_scale(p->throughput, weight), environment_radiance(fc, scene, p->direction));
  p->radiance = v3_select(p->radiance, v3_add(p->radiance, seen), escaped);
}

// The end of a path whose ray escaped the scene into an environment (shade_escaped, and the
// megakernel's loop): the escaped ray is counted, and what it sees of the environment added.
SWELL_INLINE void shade_escaped_vertex(__constant const FrameConstants* fc, const SceneView* scene,
                                       lane_int escaped, PathState* p) {
  p->rays += select((lane_float)(0.0f), (lane_float)(1.0f), escaped);
  add_environment(fc, scene, escaped, p);
}

// Whether light sampling has anything to sample: area or punctual lights, or an environment.
#define SWELL_HAS_LIGHTS(fc) ((fc)->num_emitters > 0 || (fc)->env_kind != SWELL_ENV_NONE)

// A point on a light chosen by light sampling, seen from a vertex.
typedef struct LightSample {
  lane_vec3 wi;    // unit direction from the vertex to the point
  lane_float pdf;  // solid-angle density of wi: P(emitter) / area * dist^2 / cos_y; a delta
                   // light's P(emitter) alone
  // Le of the emitter; of a delta light, what arrives at the vertex: I falloff / dist^2 (point,
  // spot) or the irradiance E (directional), so that f Li cos / pdf is its estimate either way.
  lane_vec3 radiance;
  lane_vec3 target;      // the point, moved off the light towards the vertex
  lane_int environment;  // mask: the sample is a direction to infinity (environment, directional)
  // Mask: a punctual light, which no BSDF ray can find: its sample is weighed 1, not by MIS.
  lane_int delta;
} LightSample;

// The MIS weight of a light sample whose BSDF density is bsdf_pdf: the power heuristic, or 1
// with light sampling only and for a delta light (Veach 1997, section 9.2.4: a strategy that is
// the only one to find a light takes all of its weight).
SWELL_INLINE lane_float light_sample_weight(__constant const FrameConstants* fc,
                                            const LightSample* ls, lane_float bsdf_pdf) {
  if (fc->lights != SWELL_LIGHTS_MIS) return (lane_float)(1.0f);
  return select(power_heuristic(ls->pdf, bsdf_pdf), (lane_float)(1.0f), ls->delta);
}

// Light sampling (next-event estimation) from x: the environment with probability
// fc->env_select, else an emitter; both choices are by power (host/render/device_scene.cpp). An
// emitter is picked with probability proportional to its power, then a point on it uniformly or,
// near it, a direction uniformly over its solid angle (triangle_light.h); a direction towards the
// environment by environment.h's distribution. The table's entries after the triangles are the
// punctual lights (DeltaLight): towards a point or spot light's position, or against a
// directional light's direction to infinity, with the spot's falloff, density P(entry) alone
// (docs/sampling.md, "Delta lights"). One 2D pair of numbers (u1, u2) does it all: u1
// makes the choices and, rescaled to what remains of it within the chosen step, places the
// point with u2, so the pair's (0,2)-net stratifies the points on each light too, where a
// separate choice number would leave each light a random subset of the net. Returns the mask of
// the lanes of `alive` where the sample can contribute (the light point faces x; the direction
// has density).
SWELL_INLINE lane_int sample_light(__constant const FrameConstants* fc, const SceneView* scene,
                                   lane_int bounce, const PathState* p, lane_vec3 x, lane_int alive,
                                   LightSample* ls) {
  lane_float u1, u2;
  path_uniform2(fc, p, bounce, SWELL_RNG_LIGHT_U, &u1, &u2);
  lane_int pick_env = u1 < fc->env_select;  // never when env_select is 0, always at 1
  lane_int valid = (lane_int)(0);
  ls->wi = ls->radiance = ls->target = v3(0.0f, 0.0f, 0.0f);
  ls->pdf = 0.0f;
  ls->environment = pick_env;
  ls->delta = (lane_int)(0);
  if (fc->num_emitters > 0 && lane_any(alive & !pick_env)) {
    // The remainder of u1, uniform in [0, 1) again (u1 itself when env_select is 0).
    lane_float u_emitter = (u1 - fc->env_select) / (1.0f - fc->env_select);
    lane_int emitter = sample_emitter_index(scene->emitters, fc->num_emitters, u_emitter);
    lane_float u_point = emitter_remainder(scene->emitters, emitter, u_emitter);
    lane_int entry = lane_gather_int(SWELL_EMITTER_TRIANGLE, emitter);
    // A punctual light's entry (< 0): triangle 0 stands in for the triangle code's reads.
    lane_int delta = alive & (!pick_env) & (entry < 0);
    lane_int light = max(entry, 0);
    lane_vec3 l0 = lane_gather_vec3(SWELL_TRI_V0, light);
    lane_vec3 l1 = lane_gather_vec3(SWELL_TRI_V1, light);
    lane_vec3 l2 = lane_gather_vec3(SWELL_TRI_V2, light);
    lane_vec3 ny = lane_gather_vec3(SWELL_TRI_NORMAL, light);
    // Emitter::pdf_select includes the 1 - env_select of choosing an emitter at all.
    lane_float pdf_select = lane_gather_float(SWELL_EMITTER_PDF, emitter);
    lane_float area = lane_gather_float(SWELL_EMITTER_AREA, emitter);
    // By area: a uniform point y on the triangle.
    lane_float bary1, bary2;
    sample_uniform_triangle(u_point, u2, &bary1, &bary2);
    lane_vec3 y = v3_add(v3_add(v3_scale(l0, 1.0f - bary1 - bary2), v3_scale(l1, bary1)),
                         v3_scale(l2, bary2));
    lane_vec3 to_light = v3_sub(y, x);
    lane_float dist2 = v3_dot(to_light, to_light);
    ls->wi = v3_scale(to_light, 1.0f / sqrt(dist2));
    lane_float ny_wi = v3_dot(ny, ls->wi);
    lane_float cos_y = fc->two_sided_lights ? fabs(ny_wi) : -ny_wi;
    ls->pdf = pdf_select / area * dist2 / cos_y;
    lane_int sampled = (cos_y > 0.0f) & (dist2 > 0.0f);
    // Near the light, by solid angle: y where a direction uniform over the light's spherical
    // triangle meets its plane.
    lane_int by_solid_angle =
        alive & (!pick_env) & (!delta) & use_solid_angle(fc, x, l0, l1, l2, ny);
    if (lane_any(by_solid_angle)) {
      SphericalTriangle st = spherical_triangle(x, l0, l1, l2);
      lane_vec3 wi = sample_spherical_triangle(&st, u_point, u2);
      lane_float wi_ny = v3_dot(ny, wi);
      lane_float t = v3_dot(ny, v3_sub(l0, x)) / wi_ny;
      lane_float cos_wi = fc->two_sided_lights ? fabs(wi_ny) : -wi_ny;
      ls->wi = v3_select(ls->wi, wi, by_solid_angle);
      y = v3_select(y, v3_add(x, v3_scale(wi, t)), by_solid_angle);
      ny_wi = select(ny_wi, wi_ny, by_solid_angle);
      ls->pdf = select(ls->pdf, pdf_select / st.solid_angle, by_solid_angle);
      sampled =
          select(sampled, (cos_wi > 0.0f) & (t > 0.0f) & (st.solid_angle > 0.0f), by_solid_angle);
    }
    // Le at y, which an emission texture varies: y's barycentrics, which the solid-angle sample
    // does not give, from its position (the areas of the sub-triangles, by the normal equations
    // of y - l0 = b1 e1 + b2 e2; Ericson, "Real-Time Collision Detection", 3.4). Without textures
    // emitted_radiance reads no barycentrics, so the hot path skips them.
    if (fc->has_textures && lane_any(by_solid_angle)) {
      lane_vec3 e1 = v3_sub(l1, l0), e2 = v3_sub(l2, l0), d = v3_sub(y, l0);
      lane_float d11 = v3_dot(e1, e1), d12 = v3_dot(e1, e2), d22 = v3_dot(e2, e2);
      lane_float dd1 = v3_dot(d, e1), dd2 = v3_dot(d, e2);
      lane_float inv = 1.0f / (d11 * d22 - d12 * d12);
      bary1 = select(bary1, (d22 * dd1 - d12 * dd2) * inv, by_solid_angle);
      bary2 = select(bary2, (d11 * dd2 - d12 * dd1) * inv, by_solid_angle);
    }
    ls->radiance = emitted_radiance(fc, scene, lane_gather_int(SWELL_TRI_MATERIAL, light), light,
                                    bary1, bary2, alive & (!pick_env) & (!delta));
    // Offset the light point towards x too, so the light itself never blocks the ray.
    ls->target = offset_ray_origin(y, v3_select(v3_neg(ny), ny, ny_wi < 0.0f));
    valid = (!pick_env) & sampled;
    if (fc->num_delta_lights > 0 && lane_any(delta)) {
      lane_int index = select((lane_int)(0), SWELL_DELTA_LIGHT_INDEX(entry), delta);
      lane_int directional = lane_gather_int(SWELL_DELTA_TYPE, index) == SWELL_DELTA_DIRECTIONAL;
      lane_vec3 position = lane_gather_vec3(SWELL_DELTA_POSITION, index);
      lane_vec3 axis = lane_gather_vec3(SWELL_DELTA_DIRECTION, index);
      lane_vec3 to_light = v3_sub(position, x);
      lane_float d2 = select(v3_dot(to_light, to_light), (lane_float)(1.0f), directional);
      lane_vec3 wi = v3_select(v3_scale(to_light, 1.0f / sqrt(d2)), v3_neg(axis), directional);
      // KHR_lights_punctual's spot falloff; a point or directional light has scale 0, offset 1.
      lane_float s = clamp(-v3_dot(axis, wi) * lane_gather_float(SWELL_DELTA_ANGLE_SCALE, index) +
                               lane_gather_float(SWELL_DELTA_ANGLE_OFFSET, index),
                           0.0f, 1.0f);
      lane_vec3 arriving = v3_scale(lane_gather_vec3(SWELL_DELTA_INTENSITY, index), s * s / d2);
      ls->wi = v3_select(ls->wi, wi, delta);
      ls->radiance = v3_select(ls->radiance, arriving, delta);
      ls->pdf = select(ls->pdf, pdf_select, delta);
      // A directional light's shadow ray leaves the scene, as the environment's does.
      ls->target = v3_select(
          ls->target,
          v3_select(position, v3_add(x, v3_scale(wi, fc->env_shadow_length)), directional), delta);
      ls->environment |= delta & directional;
      ls->delta = delta;
      valid = select(valid, (d2 > 0.0f) & (s > 0.0f), delta);
    }
  }
  if (fc->env_kind != SWELL_ENV_NONE && lane_any(alive & pick_env)) {
    // u1 within [0, env_select), rescaled to [0, 1) for the environment.
    lane_float u_env = fmin(u1 / fc->env_select, 0x1.fffffep-1f);
    lane_vec3 wi;
    lane_float pdf = fc->env_select * environment_sample(fc, scene, u_env, u2, &wi);
    ls->wi = v3_select(ls->wi, wi, pick_env);
    ls->pdf = select(ls->pdf, pdf, pick_env);
    ls->radiance = v3_select(ls->radiance, environment_radiance(fc, scene, wi), pick_env);
    // A point beyond the scene, so the shadow ray tests everything in between.
    ls->target = v3_select(ls->target, v3_add(x, v3_scale(wi, fc->env_shadow_length)), pick_env);
    valid |= pick_env & (pdf > 0.0f);
  }
  return alive & valid;
}

// Russian roulette's survival probability q for a path with this throughput (--roulette), from
// roulette_start on (roulette, end_dark_last_rays).
SWELL_INLINE lane_float roulette_probability(__constant const FrameConstants* fc,
                                             lane_vec3 throughput) {
  lane_float m = v3_max_component(throughput);
  return fmin(fc->roulette_rule == SWELL_ROULETTE_SQRT ? sqrt(m) : m, 1.0f);
}

// Russian roulette (Arvo and Kirk 1990): from fc->roulette_start on, the path that left vertex
// `bounce` goes on past the vertex its ray found with probability q = min(1, sqrt(max
// throughput)), its throughput divided by q, so the estimator stays unbiased while dim paths stop
// early. The square root (as Cycles has it) ends paths later than q = throughput
// (SWELL_ROULETTE_THROUGHPUT, pbrt-v3's rule) would: a path that survives is boosted less, so the
// rare one that reaches a bright spot late (the gap between the Cornell box's ceiling and its
// two-sided light) makes a smaller firefly, for about 5% more rays per path.
// It is played at that next vertex (begin_vertex), after the emission found there is added with
// the throughput as it was, as Cycles does (integrator_intersect_terminate): a path that roulette
// ends loses what lies beyond the hit, not the light it hits, for the price of tracing its ray.
// On the two-sided Cornell reference (256x256, 256 spp, 64 bounces, seeds 1-8) that lowered
// relMSE from 0.01184 to 0.00959 for 1.09x the time; on the one-sided default box it bought no
// noise for 1.10x the time, most of which end_dark_last_rays has since taken back (0.93x the
// time there; docs/sampling.md, "Russian roulette"). q and the draw depend only on the
// throughput and on (pixel, sample, bounce), so playing it a vertex later changes no other
// number. Returns the lanes of `alive` that survive.
SWELL_INLINE lane_int roulette(__constant const FrameConstants* fc, lane_int bounce, PathState* p,
                               lane_int alive) {
  // Only the lanes at roulette_start or later play; the others keep q = 1 (their draw is below 1,
  // and their throughput is scaled by exactly 1).
  lane_int plays = bounce >= fc->roulette_start;
  if (!lane_any(alive & plays)) return alive;
  lane_float q = select((lane_float)(1.0f), roulette_probability(fc, p->throughput), plays);
  // A camera ray's hit (bounce -1 here) never plays; its lanes draw bounce 0's number, unused.
  alive &= path_uniform(fc, p, max(bounce, 0), SWELL_RNG_ROULETTE) < q;
  p->throughput = v3_scale(p->throughput, 1.0f / q);
  return alive;
}

// Whether the ray o + t d (t > 0) of each lane may meet an emissive triangle: a slab test against
// the padded box around them (FrameConstants::emission_lo, emission_hi). It is conservative as
// pbrt-v3's Bounds3::IntersectP is (PBR 3rd ed., section 3.9.2): the exit distance is enlarged by
// 2 gamma(3) for the rounding of the slab distances, so a ray whose closest hit emits always
// passes. A direction component is clamped away from 0 as in setup_ray (bvh_traverse.h), so no
// slab distance is 0 * inf.
SWELL_INLINE lane_int ray_may_find_emission(__constant const FrameConstants* fc, lane_vec3 o,
                                            lane_vec3 d) {
  if (!fc->has_emission) return (lane_int)(0);
  const float tiny = 1e-20f;
  lane_float t_near = 0.0f, t_far = INFINITY;
#define SWELL_SLAB(axis, a)                                                               \
  {                                                                                       \
    lane_float inv =                                                                      \
        1.0f / select(copysign((lane_float)(tiny), d.axis), d.axis, fabs(d.axis) > tiny); \
    lane_float t0 = (fc->emission_lo[a] - o.axis) * inv;                                  \
    lane_float t1 = (fc->emission_hi[a] - o.axis) * inv;                                  \
    t_near = fmax(t_near, fmin(t0, t1));                                                  \
    t_far = fmin(t_far, fmax(t0, t1));                                                    \
  }
  SWELL_SLAB(x, 0)
  SWELL_SLAB(y, 1)
  SWELL_SLAB(z, 2)
#undef SWELL_SLAB
  return t_near <= t_far * 1.00000036f;
}

// -D SWELL_END_DARK_RAYS=0 traces those rays anyway (the tests compare the two films).
#ifndef SWELL_END_DARK_RAYS
#define SWELL_END_DARK_RAYS 1
#endif

// A path whose next vertex cannot scatter (roulette will end it there, or that vertex is past
// the bounce limit) traces its ray only for the light the ray finds: the emission it hits
// (begin_vertex) or the environment if it escapes. Where the ray cannot meet an emissive triangle
// (ray_may_find_emission) and there is no environment, or with light sampling only (--lights
// nee) after a bounce that is not a delta one, it finds none: such a path ends here, at the
// vertex it leaves, with the radiance it would have ended with, and its ray is never traced.
// With an environment, the ray that cannot meet an emissive triangle is marked escape_only: the
// intersect stage then only asks whether anything blocks it (intersect_sorted), and a blocked
// path ends there without shading, as its closest hit would have ended it. Cycles ends these
// paths after tracing the ray, without shading, when the hit's shader emits nothing
// (integrator_intersect_terminate, intersect_closest.h); here the roulette number is known a
// vertex earlier, so the ray is not traced, or traced for any hit only. roulette() draws the same
// number from the same throughput again at the next vertex, so both decide alike. Returns the
// lanes of `alive` that go on; called last in shade_vertex and shade_material_vertex, after p
// holds the new ray and throughput.
SWELL_INLINE lane_int end_dark_last_rays(__constant const FrameConstants* fc, lane_int bounce,
                                         PathState* p, lane_int alive) {
  p->escape_only = (lane_int)(0);
#if SWELL_END_DARK_RAYS
  if (!lane_any(alive)) return alive;
  lane_int last = alive & (bounce >= fc->max_bounces);
  lane_int plays = alive & !last & (bounce >= fc->roulette_start);
  if (lane_any(plays)) {
    // !(u < q) as roulette() has it, so a NaN q decides alike too.
    lane_float q = roulette_probability(fc, p->throughput);
    last |= plays & !(path_uniform(fc, p, bounce, SWELL_RNG_ROULETTE) < q);
  }
  if (!lane_any(last)) return alive;
  lane_int counts = fc->lights == SWELL_LIGHTS_NEE ? !(p->bsdf_pdf > 0.0f) : lane_true;
  lane_int unlit = last & counts & !ray_may_find_emission(fc, p->origin, p->direction);
  lane_int dark = last & !counts;
  if (fc->env_kind == SWELL_ENV_NONE) {
    dark |= unlit;
  } else {
    p->escape_only = unlit;
  }
  return alive & !dark;
#else
  return alive;
#endif
}

// The shading normal a tangent-space normal map gives (glTF 2.0, 3.9.3, normalTexture; MTL norm),
// in the lanes of `mapped`: with (x, y, z) = (2 texel - 1) * (scale, scale, 1), the normal
// normalize(x T + y B + z N) in the frame of the surface's own normal N (sp->ns unflipped), its
// interpolated vertex tangent T made orthogonal to N (Gram-Schmidt) and the bitangent
// B = w cross(N, T), w the tangent's sign. A texel that tilts nothing (x = y = 0) leaves the
// normal as it is, bit for bit. Returns the lanes it changed; *normal holds their new normal.
SWELL_INLINE lane_int normal_mapped(const SceneView* scene, const SurfacePoint* sp,
                                    lane_int texture, lane_int uvs, lane_float scale, lane_float b1,
                                    lane_float b2, lane_int mapped, lane_vec3* normal) {
#define SWELL_UV_TANGENTS(i) scene->uvs[i].tangents
  lane_int tangents = lane_gather_int(SWELL_UV_TANGENTS, uvs);
#undef SWELL_UV_TANGENTS
  mapped &= tangents >= 0;
  if (!lane_any(mapped)) return mapped;
  tangents = select((lane_int)(0), tangents, mapped);
  lane_float alpha;
  lane_vec3 texel = texture_at_hit(scene, texture, uvs, b1, b2, &alpha);
  lane_float x = (2.0f * texel.x - 1.0f) * scale, y = (2.0f * texel.y - 1.0f) * scale;
  lane_float z = 2.0f * texel.z - 1.0f;
  mapped &= (x != 0.0f) | (y != 0.0f);
#define SWELL_TAN_T0(i) scene->tangents[i].t0
#define SWELL_TAN_T1(i) scene->tangents[i].t1
#define SWELL_TAN_T2(i) scene->tangents[i].t2
#define SWELL_TAN_W0(i) scene->tangents[i].t0[3]
  lane_float b0 = 1.0f - b1 - b2;
  lane_vec3 t = v3_add(v3_add(v3_scale(lane_gather_vec3(SWELL_TAN_T0, tangents), b0),
                              v3_scale(lane_gather_vec3(SWELL_TAN_T1, tangents), b1)),
                       v3_scale(lane_gather_vec3(SWELL_TAN_T2, tangents), b2));
  lane_float w = lane_gather_float(SWELL_TAN_W0, tangents);
#undef SWELL_TAN_T0
#undef SWELL_TAN_T1
#undef SWELL_TAN_T2
#undef SWELL_TAN_W0
  lane_vec3 n = v3_select(sp->ns, v3_neg(sp->ns), sp->flipped);
  t = v3_sub(t, v3_scale(n, v3_dot(n, t)));
  lane_float len2 = v3_dot(t, t);
  // A tangent along the normal (degenerate texture coordinates): any frame, as the tilt has no
  // direction to follow.
  lane_vec3 any_t, any_b;
  orthonormal_basis(n, &any_t, &any_b);
  t = v3_select(any_t, v3_scale(t, 1.0f / sqrt(fmax(len2, 1e-30f))), len2 > 1e-12f);
  lane_vec3 b = v3_scale(v3_cross(n, t), select((lane_float)(1.0f), (lane_float)(-1.0f), w < 0.0f));
  *normal = v3_normalize(v3_add(v3_add(v3_scale(t, x), v3_scale(b, y)), v3_scale(n, z)));
  return mapped;
}

// The shading normal a height map gives (bump mapping; MTL map_bump/bump with -bm), in the lanes
// of `mapped`: the height h = bump_scale * (the texel's mean of R, G and B) displaces the surface
// along its normal N, and the displaced surface's normal is, to first order (Blinn 1978; the
// surface-gradient form of Mikkelsen, "Bump Mapping Unparametrized Surfaces on the GPU", 2010,
// eq. 3, with the texture-space derivatives in place of the screen-space ones)
//   N' = normalize(|d| N - sign(d) (h_u R1 + h_v R2)),  R1 = dpdv x N,  R2 = N x dpdu,
//   d = dpdu . R1,
// with dpdu, dpdv the triangle's position derivatives in its texture coordinates, and h_u, h_v
// the height's derivatives: central differences one texel apart on the image (exact for a
// bilinear ramp), chained through the texture's transform. They depend on the texture and the
// surface only, not on the screen. A flat height (h_u = h_v = 0) leaves the normal as it is, bit
// for bit. Returns the lanes it changed; *normal holds their new normal.
SWELL_INLINE lane_int bump_mapped(const SceneView* scene, const SurfacePoint* sp, lane_int prim,
                                  lane_int texture, lane_int uvs, lane_float scale, lane_float b1,
                                  lane_float b2, lane_int mapped, lane_vec3* normal) {
  lane_float s, t;
  texture_position(scene, texture, uvs, b1, b2, &s, &t);
#define SWELL_TEX_WIDTH(i) scene->textures[i].width
#define SWELL_TEX_HEIGHT(i) scene->textures[i].height
#define SWELL_TEX_M0(i) scene->textures[i].transform[0]
#define SWELL_TEX_M1(i) scene->textures[i].transform[1]
#define SWELL_TEX_M3(i) scene->textures[i].transform[3]
#define SWELL_TEX_M4(i) scene->textures[i].transform[4]
  lane_float ds =
      1.0f / lane_convert_float(max(lane_gather_int(SWELL_TEX_WIDTH, texture), (lane_int)(1)));
  lane_float dt =
      1.0f / lane_convert_float(max(lane_gather_int(SWELL_TEX_HEIGHT, texture), (lane_int)(1)));
  lane_float m0 = lane_gather_float(SWELL_TEX_M0, texture);
  lane_float m1 = lane_gather_float(SWELL_TEX_M1, texture);
  lane_float m3 = lane_gather_float(SWELL_TEX_M3, texture);
  lane_float m4 = lane_gather_float(SWELL_TEX_M4, texture);
#undef SWELL_TEX_WIDTH
#undef SWELL_TEX_HEIGHT
#undef SWELL_TEX_M0
#undef SWELL_TEX_M1
#undef SWELL_TEX_M3
#undef SWELL_TEX_M4
  lane_float alpha;
  lane_vec3 hs1 = texture_rgba(scene, texture, s + ds, t, &alpha);
  lane_vec3 hs0 = texture_rgba(scene, texture, s - ds, t, &alpha);
  lane_vec3 ht1 = texture_rgba(scene, texture, s, t + dt, &alpha);
  lane_vec3 ht0 = texture_rgba(scene, texture, s, t - dt, &alpha);
  lane_float dh_ds = (hs1.x + hs1.y + hs1.z - hs0.x - hs0.y - hs0.z) * (scale / (6.0f * ds));
  lane_float dh_dt = (ht1.x + ht1.y + ht1.z - ht0.x - ht0.y - ht0.z) * (scale / (6.0f * dt));
  lane_float hu = dh_ds * m0 + dh_dt * m3;
  lane_float hv = dh_ds * m1 + dh_dt * m4;
  mapped &= (hu != 0.0f) | (hv != 0.0f);
  if (!lane_any(mapped)) return mapped;
    // dpdu, dpdv of the triangle (PBR 3rd ed., section 3.6.2).
#define SWELL_UV0(i) scene->uvs[i].uv[0]
#define SWELL_UV1(i) scene->uvs[i].uv[1]
#define SWELL_UV2(i) scene->uvs[i].uv[2]
#define SWELL_UV3(i) scene->uvs[i].uv[3]
#define SWELL_UV4(i) scene->uvs[i].uv[4]
#define SWELL_UV5(i) scene->uvs[i].uv[5]
  lane_float u0 = lane_gather_float(SWELL_UV0, uvs), v0 = lane_gather_float(SWELL_UV1, uvs);
  lane_float du1 = lane_gather_float(SWELL_UV2, uvs) - u0;
  lane_float dv1 = lane_gather_float(SWELL_UV3, uvs) - v0;
  lane_float du2 = lane_gather_float(SWELL_UV4, uvs) - u0;
  lane_float dv2 = lane_gather_float(SWELL_UV5, uvs) - v0;
#undef SWELL_UV0
#undef SWELL_UV1
#undef SWELL_UV2
#undef SWELL_UV3
#undef SWELL_UV4
#undef SWELL_UV5
  lane_vec3 p0 = lane_gather_vec3(SWELL_TRI_V0, prim);
  lane_vec3 e1 = v3_sub(lane_gather_vec3(SWELL_TRI_V1, prim), p0);
  lane_vec3 e2 = v3_sub(lane_gather_vec3(SWELL_TRI_V2, prim), p0);
  lane_float det = du1 * dv2 - dv1 * du2;
  mapped &= fabs(det) > 1e-20f;
  lane_float inv = 1.0f / select((lane_float)(1.0f), det, mapped);
  lane_vec3 dpdu = v3_scale(v3_sub(v3_scale(e1, dv2), v3_scale(e2, dv1)), inv);
  lane_vec3 dpdv = v3_scale(v3_sub(v3_scale(e2, du1), v3_scale(e1, du2)), inv);
  lane_vec3 n = v3_select(sp->ns, v3_neg(sp->ns), sp->flipped);
  lane_vec3 r1 = v3_cross(dpdv, n), r2 = v3_cross(n, dpdu);
  lane_float d = v3_dot(dpdu, r1);
  lane_vec3 gradient = v3_add(v3_scale(r1, hu), v3_scale(r2, hv));
  lane_vec3 bumped =
      v3_sub(v3_scale(n, fabs(d)),
             v3_scale(gradient, select((lane_float)(1.0f), (lane_float)(-1.0f), d < 0.0f)));
  lane_float len2 = v3_dot(bumped, bumped);
  mapped &= len2 > 0.0f;
  *normal = v3_scale(bumped, 1.0f / sqrt(fmax(len2, 1e-30f)));
  return mapped;
}

// The shading normal of the lanes of `alive` whose material has a normal map (normal_mapped) or a
// height map (bump_mapped) and whose triangle has texture coordinates: sp->ns becomes the
// textured normal, on the side the ray came from, and the lane is marked smooth, so that the
// geometric normal still decides sides (a direction counts only where both normals put it on the
// same side: no light leaks through the surface). A textured normal that faces away from the
// viewer is not used (as surface_point does with vertex normals).
SWELL_INLINE void shading_normal_from_textures(__constant const FrameConstants* fc,
                                               const SceneView* scene, lane_int prim, lane_float b1,
                                               lane_float b2, lane_vec3 direction, lane_int alive,
                                               SurfacePoint* sp) {
  if (!fc->has_textures) return;
#define SWELL_MAT_NORMAL_TEXTURE(i) scene->materials[i].normal_texture
#define SWELL_MAT_NORMAL_SCALE(i) scene->materials[i].normal_scale
#define SWELL_MAT_BUMP_TEXTURE(i) scene->materials[i].bump_texture
#define SWELL_MAT_BUMP_SCALE(i) scene->materials[i].bump_scale
#define SWELL_TRI_UVS(i) scene->triangles[i].uvs
  lane_int normal_texture = lane_gather_int(SWELL_MAT_NORMAL_TEXTURE, sp->material);
  lane_int bump_texture = lane_gather_int(SWELL_MAT_BUMP_TEXTURE, sp->material);
  if (!lane_any(alive & ((normal_texture >= 0) | (bump_texture >= 0)))) return;
  lane_int uvs = lane_gather_int(SWELL_TRI_UVS, prim);
  lane_int normal_uvs = uvs, bump_uvs = uvs;
  lane_int by_normal = textured_lanes(alive, &normal_texture, &normal_uvs);
  lane_int by_bump = textured_lanes(alive & !by_normal, &bump_texture, &bump_uvs);
  lane_vec3 normal = sp->ns;
  lane_int changed = (lane_int)(0);
  if (lane_any(by_normal)) {
    lane_float scale = lane_gather_float(SWELL_MAT_NORMAL_SCALE, sp->material);
    lane_vec3 mapped;
    lane_int m =
        normal_mapped(scene, sp, normal_texture, normal_uvs, scale, b1, b2, by_normal, &mapped);
    normal = v3_select(normal, mapped, m);
    changed |= m;
  }
  if (lane_any(by_bump)) {
    lane_float scale = lane_gather_float(SWELL_MAT_BUMP_SCALE, sp->material);
    lane_vec3 bumped;
    lane_int m =
        bump_mapped(scene, sp, prim, bump_texture, bump_uvs, scale, b1, b2, by_bump, &bumped);
    normal = v3_select(normal, bumped, m);
    changed |= m;
  }
#undef SWELL_MAT_NORMAL_TEXTURE
#undef SWELL_MAT_NORMAL_SCALE
#undef SWELL_MAT_BUMP_TEXTURE
#undef SWELL_MAT_BUMP_SCALE
#undef SWELL_TRI_UVS
  if (!lane_any(changed)) return;
  normal = v3_select(normal, v3_neg(normal), sp->flipped);  // on the side the ray came from
  changed &= -v3_dot(normal, direction) > 0.0f;
  sp->ns = v3_select(sp->ns, normal, changed);
  sp->smooth |= changed;
}

// The start every path vertex shares (shade_vertex, shade_material_vertex): counts the ray that
// found the hit, finds the surface point (*sp, and in *prim a triangle index valid in every lane)
// and adds the emission seen there, then plays Russian roulette for the path's ray (roulette).
// Returns the lanes of `active` that go on to scatter here: those whose ray hit something (an
// escaped ray ends its path here when there is no environment; with one, intersect_sorted sends
// it to shade_escaped instead) and survived roulette, none past the bounce limit. Cycles'
// bounce counting: with max_bounces = N a path scatters at most N + 1 times; the ray leaving the
// last scattering vertex is traced only to pick up the emission it hits.
SWELL_INLINE lane_int begin_vertex(__constant const FrameConstants* fc, const SceneView* scene,
                                   lane_int bounce, lane_int active, Hit hit, PathState* p,
                                   SurfacePoint* sp, lane_int* prim) {
  p->rays += select((lane_float)(0.0f), (lane_float)(1.0f), active);  // the ray that found this hit
  lane_int alive = active & (hit.prim >= 0);
  if (!lane_any(alive)) return alive;
  *prim = select((lane_int)(0), hit.prim, alive);
  *sp = surface_point(scene, *prim, hit.b1, hit.b2, p->direction, alive);
  shading_normal_from_textures(fc, scene, *prim, hit.b1, hit.b2, p->direction, alive, sp);
  add_emission(fc, scene, hit, *prim, sp, alive, p);
  alive &= bounce <= fc->max_bounces;
  return roulette(fc, bounce - 1, p, alive);
}

// Shades the vertex where the ray of each path in `active` hit `hit` (at path depth `bounce`, 0
// for the camera ray's hit), for paths whose hit has a diffuse material (SWELL_KIND_DIFFUSE) or
// none (a miss). Adds emission to p->radiance, fills *shadow and sets *has_shadow in the lanes
// where light sampling produced a contribution to test, and returns the mask of the paths that
// continue with a new ray. Only radiance and rays are kept as they were in the lanes outside
// `active`; the other fields of *p are valid only in the lanes of the returned mask, and *shadow
// only where *has_shadow is set. A path whose one-path code would end here leaves the mask
// instead: `alive &= condition` where the early return tested !condition, which decides alike
// because those inputs (wl.z, the roulette draw) are never NaN.
SWELL_INLINE lane_int shade_vertex(__constant const FrameConstants* fc, const SceneView* scene,
                                   lane_int bounce, lane_int active, Hit hit, PathState* p,
                                   ShadowRay* shadow, lane_int* has_shadow) {
  *has_shadow = (lane_int)(0);
  SurfacePoint sp;
  lane_int prim;
  lane_int alive = begin_vertex(fc, scene, bounce, active, hit, p, &sp, &prim);
  if (!lane_any(alive)) return alive;

  lane_vec3 albedo = diffuse_albedo(fc, scene, sp.material, prim, hit.b1, hit.b2, alive);
  lane_vec3 origin = offset_ray_origin(sp.x, sp.n);

  // Light sampling (next-event estimation).
  if (fc->lights != SWELL_LIGHTS_BSDF && SWELL_HAS_LIGHTS(fc)) {
    LightSample ls;
    lane_int faces = sample_light(fc, scene, bounce, p, sp.x, alive, &ls);
    lane_float cos_x = v3_dot(sp.ns, ls.wi);
    faces &= (cos_x > 0.0f) & (!sp.smooth | (v3_dot(sp.n, ls.wi) > 0.0f));
    if (lane_any(faces)) {
      lane_float bsdf_pdf = fc->sampling != SWELL_SAMPLING_UNIFORM
                                ? cosine_hemisphere_pdf(cos_x)
                                : (lane_float)(uniform_hemisphere_pdf());
      lane_float weight = light_sample_weight(fc, &ls, bsdf_pdf);
      lane_vec3 contribution = v3_scale(v3_mul(v3_mul(p->throughput, albedo), ls.radiance),
                                        SWELL_INV_PI * cos_x * weight / ls.pdf);
      lane_int shadowed = faces & (v3_max_component(contribution) > 0.0f);
      shadow->origin = origin;
      shadow->direction = v3_sub(ls.target, origin);
      shadow->far_first = select((lane_float)(0.0f), (lane_float)(1.0f), ls.environment);
      shadow->contribution = contribution;
      *has_shadow = shadowed;
      p->rays += select((lane_float)(0.0f), (lane_float)(1.0f), shadowed);
    }
  }

  // With light sampling only, the last bounce ray could only find emission, which it ignores.
  if (fc->lights == SWELL_LIGHTS_NEE) alive &= bounce != fc->max_bounces;
  if (!lane_any(alive)) return alive;

  // The diffuse bounce, around the shading normal.
  lane_float u3, u4;
  path_uniform2(fc, p, bounce, SWELL_RNG_BSDF_U, &u3, &u4);
  lane_vec3 wl;  // bounce direction in the local frame (z along the normal)
  lane_float pdf;
  lane_vec3 weight;
  if (fc->sampling != SWELL_SAMPLING_UNIFORM) {
    wl = sample_cosine_hemisphere(u3, u4);
    pdf = cosine_hemisphere_pdf(wl.z);
    weight = albedo;  // (rho / pi) cos / (cos / pi)
  } else {
    wl = sample_uniform_hemisphere(u3, u4);
    pdf = uniform_hemisphere_pdf();
    weight = v3_scale(albedo, 2.0f * wl.z);  // (rho / pi) cos * 2 pi
  }
  alive &= wl.z > 0.0f;  // on the horizon: zero contribution
  lane_vec3 t, b;
  orthonormal_basis(sp.ns, &t, &b);
  p->throughput = v3_mul(p->throughput, weight);
  p->origin = origin;
  p->direction =
      v3_normalize(v3_add(v3_add(v3_scale(t, wl.x), v3_scale(b, wl.y)), v3_scale(sp.ns, wl.z)));
  // Below the geometric surface: the shading normal would let the path through it.
  alive &= !sp.smooth | (v3_dot(p->direction, sp.n) > 0.0f);
  p->bsdf_pdf = pdf;
  return end_dark_last_rays(fc, bounce, p, alive);
}

#undef SWELL_TRI_V0
#undef SWELL_TRI_V1
#undef SWELL_TRI_V2
#undef SWELL_TRI_NORMAL
#undef SWELL_TRI_NORMALS
#undef SWELL_TRI_MATERIAL
#undef SWELL_TRI_LIGHT_PDF
#undef SWELL_VN_N0
#undef SWELL_VN_N1
#undef SWELL_VN_N2
#undef SWELL_MAT_EMISSIVE
#undef SWELL_EMITTER_TRIANGLE
#undef SWELL_EMITTER_PDF
#undef SWELL_EMITTER_AREA
#undef SWELL_DELTA_POSITION
#undef SWELL_DELTA_TYPE
#undef SWELL_DELTA_DIRECTION
#undef SWELL_DELTA_ANGLE_SCALE
#undef SWELL_DELTA_INTENSITY
#undef SWELL_DELTA_ANGLE_OFFSET
