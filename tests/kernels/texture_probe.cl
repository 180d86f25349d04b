// Exposes texture lookups (kernels/textures.h) to tests/texture_sampling_test.cpp.
#include "kernels/probe_args.h"
#include "shading.h"
#include "shared/device_types.h"
#include "shared/kernel_args.h"

// Per point (x, y, mode): mode 0 reads texture `texture` at image position (s, t) = (x, y)
// (texture_rgba); mode 1 at barycentrics (b1, b2) = (x, y) of the triangle whose TriangleUVs are
// uvs[0] (texture_at_hit, through the texture's transform). The result is (rgb, alpha).
__kernel void probe_texture(SWELL_PARAMS(ProbeTexture)) {
  uint i = get_global_id(0);
  if (i >= n) return;
  SceneView scene = {.uvs = uvs,
                     .textures = textures,
                     .texels = texels,
                     .texels8 = texels8,
                     .texel_decode = texel_decode};
  float4 p = points[i];
  float alpha;
  float3 rgb = p.z > 0.5f ? texture_at_hit(&scene, texture, 0, p.x, p.y, &alpha)
                          : texture_rgba(&scene, texture, p.x, p.y, &alpha);
  out[i] = (float4)(rgb, alpha);
}
