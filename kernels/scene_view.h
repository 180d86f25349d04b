// The scene as the shading code sees it: the buffers of DeviceScene (host/render/device_scene.h),
// in one struct, and the one argument list every kernel that shades takes them in.
#ifndef SWELL_SCENE_VIEW_H
#define SWELL_SCENE_VIEW_H

#include "shared/device_types.h"

typedef struct SceneView {
  __global const ShadingTriangle* triangles;
  __global const Material* materials;
  __global const Emitter* emitters;
  __global const VertexNormals* normals;
  __global const TriangleUVs* uvs;
  // Every texture's texels and the environment map's, linear RGB; the .w of an environment
  // texel is the density with which environment sampling picks a point in it (environment.h).
  __global const float4* texels;
  // Environment sampling's cumulative distributions: env_height entries for the rows (the
  // marginal), then env_width entries for each row (the conditionals).
  __global const float* env_cdf;
} SceneView;

// The kernel arguments of a SceneView, in the order the host binds them (DeviceScene::bind_args
// in host/render/renderer.cpp), and the SceneView made of them.
#define SWELL_SCENE_ARGS                                                         \
  __global const ShadingTriangle *triangles, __global const Material *materials, \
      __global const Emitter *emitters, __global const VertexNormals *normals,   \
      __global const TriangleUVs *uvs, __global const float4 *texels,            \
      __global const float *env_cdf
#define SWELL_SCENE_PASS triangles, materials, emitters, normals, uvs, texels, env_cdf
#define SWELL_SCENE_VIEW \
  { SWELL_SCENE_PASS }

#endif  // SWELL_SCENE_VIEW_H
