// The AOVs (arbitrary output variables; --aov, docs/aovs.md): for each sample, the albedo and the
// shading normal of the first surface its camera path meets that is not a delta one (mirror,
// smooth glass), and the distance along its camera ray to the first hit, summed into the AOV
// film of the pixel as accumulate sums the radiance into the film.
//
// One kernel serves both integrators, after their batch and over the same samples, so the
// megakernel and the wavefront give the same AOVs bit for bit, and a render without AOVs never
// launches it (its cost is nothing there). It traces the sample's own camera ray (camera_ray:
// the same jitter as raygen and the megakernel) and, through delta surfaces, the sample's own
// choice among their lobes (bsdf_sample with the numbers the path draws at that bounce), so the
// AOVs are the first non-delta vertex of the very path whose radiance the film holds, as Intel
// Open Image Denoise asks of its auxiliary images ("Mirror and clear glass are followed").
// Russian roulette plays no part: it would only scale the estimate or end it at random.
//
// Work-item j owns one pixel of the batch and adds that pixel's samples in increasing sample
// order, as accumulate does, so the sums are formed in the same order whatever the wavefront.
#include "common.h"
#include "shared/kernel_args.h"

// One sample's AOVs.
typedef struct SampleAov {
  float3 albedo;  // the reflectance seen, times the colours of the delta lobes on the way
  float3 normal;  // unit world-space shading normal, on the side the path arrived from; 0: none
  float depth;    // distance along the camera ray to its first hit (any surface); 0 for a miss
  float hit;      // 1 when the camera ray hit something, else 0 (depth is averaged over these)
} SampleAov;

// Whether every lobe the material has is a delta one (mirror, smooth glass): what the path sees
// there is what the surface reflects or transmits. A black material (no lobe) is not: its albedo
// is 0.
SWELL_INLINE int delta_only(const Lobes* l) {
  return !has_smooth_lobe(l) && (l->p_mirror > 0.0f || l->p_glass > 0.0f);
}

// The albedo of a non-delta surface, by material kind (SWELL_MATERIAL_KINDS):
//   DIFFUSE  its diffuse reflectance Kd, times its texture where it has one and its vertex
//            colour (glTF COLOR_0) where it has one (diffuse_albedo)
//   GLOSSY, GLASS  the sum of the lobes' colours: Kd (textured), the glossy colour, the mirror
//            colour and the glass colour, each lobe's albedo as the BSDF's lobe choice estimates it
//            (bsdf.h: the colours scale the lobes, without Fresnel), clamped to 1 per channel
//   METALLIC_ROUGHNESS  its base colour (textured and coloured; it has no Lobes), what glTF viewers
//   and OIDN
//            take as the albedo of both its dielectric and its metal (f0 = base)
// A new kind whose lobes are not these adds its albedo here.
SWELL_INLINE float3 surface_albedo(__constant const FrameConstants* fc, const SceneView* scene,
                                   int kind, const SurfacePoint* sp, int prim, Hit hit,
                                   const Lobes* l) {
  float3 diffuse = diffuse_albedo(fc, scene, sp->material, prim, hit.b1, hit.b2, lane_true);
  if (kind == SWELL_KIND_DIFFUSE) return diffuse;
  return fmin(diffuse + l->glossy + l->mirror + l->glass, (float3)(1.0f));
}

// The AOVs of sample `sample` of `pixel`. A path that escapes before a non-delta surface sees the
// environment: its albedo is the environment's radiance along the ray, clamped to 1 per channel
// (0 without an environment), times the delta lobes' colours, and its normal 0. A path that is
// still on delta surfaces past the bounce limit (--max-bounces), or whose delta bounce is lost
// (below the geometric surface), ends with albedo 0 and normal 0.
SWELL_INLINE SampleAov sample_aov(__constant const FrameConstants* fc,
                                  __global const BvhNode* nodes,
                                  __global const TriangleBlock* blocks, const SceneView* scene,
                                  uint pixel, uint sample) {
  SampleAov a;
  a.albedo = a.normal = (float3)(0.0f);
  a.depth = a.hit = 0.0f;
  PathState p;
  p.pixel_id = sampler_pixel_id(fc, pixel);
  p.sample = sample;
  camera_ray(fc, pixel, sample, &p.origin, &p.direction);
  float3 weight = (float3)(1.0f);
  for (int bounce = 0;; ++bounce) {
    Hit hit =
        intersect_closest(nodes, blocks, p.origin, p.direction, INFINITY SWELL_WITH_SCENE(scene));
    if (hit.prim < 0) {
      if (fc->env_kind != SWELL_ENV_NONE) {
        a.albedo = weight * fmin(environment_radiance(fc, scene, p.direction), (float3)(1.0f));
      }
      return a;
    }
    if (bounce == 0) {  // the camera ray's direction is unit length, so t is the distance
      a.depth = hit.t;
      a.hit = 1.0f;
    }
    SurfacePoint sp = surface_point(scene, hit.prim, hit.b1, hit.b2, p.direction, lane_true);
    Lobes lobes = load_lobes(scene, sp.material, sp.cos_out > 0.0f);
    if (!delta_only(&lobes)) {
      int kind = scene->materials[sp.material].kind;
      a.albedo = weight * surface_albedo(fc, scene, kind, &sp, hit.prim, hit, &lobes);
      a.normal = sp.ns;
      return a;
    }
    // A delta vertex scatters while the path's would (begin_vertex: bounce <= max_bounces).
    if (bounce > fc->max_bounces) return a;
    // The lobe and direction the path itself takes here (shade_material_vertex's numbers).
    float3 t, b;
    orthonormal_basis(sp.ns, &t, &b);
    float3 wo = to_local(-p.direction, t, b, sp.ns);
    float u_lobe = path_uniform(fc, &p, bounce, SWELL_RNG_LOBE);
    float u1, u2;
    path_uniform2(fc, &p, bounce, SWELL_RNG_BSDF_U, &u1, &u2);
    float u_fresnel = path_uniform(fc, &p, bounce, SWELL_RNG_FRESNEL);
    float3 wi, w;
    float pdf;
    if (!bsdf_sample(&lobes, wo, fc->sampling, u_lobe, u1, u2, u_fresnel, &wi, &w, &pdf)) return a;
    float3 direction = normalize(to_world(wi, t, b, sp.ns));
    if (!same_side(direction, sp.n, wi.z)) return a;
    weight *= w;
    p.origin = offset_ray_origin(sp.x, wi.z > 0.0f ? sp.n : -sp.n);
    p.direction = direction;
  }
}

// aov_film holds two float4 per pixel: (albedo RGB, depth) and (normal XYZ, hits), summed over
// the pixel's samples; the host divides by the film's sample count (and depth by the hits).
__kernel void aov(SWELL_PARAMS(Aov)) {
  uint j = get_global_id(0);
  if (j >= min(count, num_pixels)) return;
  SceneView scene = SWELL_SCENE_VIEW;
  uint pixel = (uint)((first_sample + j) % num_pixels);
  float4 albedo_depth = aov_film[2 * pixel];
  float4 normal_hits = aov_film[2 * pixel + 1];
  for (uint i = j; i < count; i += num_pixels) {
    uint sample = (uint)((first_sample + i) / num_pixels);
    SampleAov a = sample_aov(fc, nodes, blocks, &scene, pixel, sample);
    albedo_depth += (float4)(a.albedo, a.depth);
    normal_hits += (float4)(a.normal, a.hit);
  }
  aov_film[2 * pixel] = albedo_depth;
  aov_film[2 * pixel + 1] = normal_hits;
}
