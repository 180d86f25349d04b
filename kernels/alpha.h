// Cut-outs: whether a surface of a MASK or BLEND material (Material::alpha_mode, glTF 2.0
// section 3.9.5 alphaMode) is there at a candidate hit, for the traversal's any-hit test
// (bvh_traverse.h, cutout_filter). Compiled only with SWELL_ALPHA_TEST; at width 1 of the shading
// code (shading.h), since the traversal runs one ray per work-item.
#ifndef SWELL_ALPHA_H
#define SWELL_ALPHA_H

#ifdef SWELL_ALPHA_TEST

// The ray's own uniform number for triangle `prim`, in [0, 1): a hash of the ray (its origin and
// direction as RaySetup holds them) and the triangle. Both integrators trace bit-identical rays,
// so the wavefront and the megakernel decide alike, and a closest-hit and an any-hit query of one
// ray see the same surfaces; the film is deterministic. Distinct rays of a path (every bounce
// starts elsewhere) give independent numbers.
SWELL_INLINE float cutout_uniform(int prim, const RaySetup* r) {
  uint h = hash_u32(as_uint(r->okx));
  h = hash_u32(h ^ as_uint(r->oky));
  h = hash_u32(h ^ as_uint(r->okz));
  h = hash_u32(h ^ as_uint(r->sx));
  h = hash_u32(h ^ as_uint(r->sy));
  h = hash_u32(h ^ as_uint(r->sz));
  return (float)(hash_u32(h ^ (uint)prim) >> 8) * 0x1.0p-24f;
}

// alpha = alpha_factor x the alpha_texture's alpha at the hit (a triangle without texture
// coordinates reads no texture) x the vertex colour's alpha (glTF COLOR_0's A; 1 where the
// triangle has none), as glTF 2.0 section 3.9.2 defines the base colour's alpha. MASK: the surface
// is there where alpha >= alpha_cutoff. BLEND: it is there with probability alpha (a stochastic,
// unbiased stand-in for alpha blending).
bool cutout_present(const SceneView* scene, int prim, float b1, float b2, const RaySetup* r) {
  __global const ShadingTriangle* tri = &scene->triangles[prim];
  __global const Material* m = &scene->materials[tri->material];
  float alpha = m->alpha_factor;
  if (m->alpha_texture >= 0 && tri->uvs >= 0) {
    float a;
    texture_at_hit(scene, m->alpha_texture, tri->uvs, b1, b2, &a);
    alpha *= a;
  }
  // Only a triangle with TriangleUVs or vertex colours has any (uvs != -1); the others read
  // nothing more.
  if (tri->uvs != -1) {
    float a;
    vertex_color(scene, prim, b1, b2, lane_true, &a);
    alpha *= a;
  }
  if (m->alpha_mode == SWELL_ALPHA_MASK) return alpha >= m->alpha_cutoff;
  if (m->alpha_mode == SWELL_ALPHA_BLEND) return cutout_uniform(prim, r) < alpha;
  return true;
}

#endif  // SWELL_ALPHA_TEST
#endif  // SWELL_ALPHA_H
