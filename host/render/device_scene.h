// The scene in device memory: BVH, shading triangles, materials and the light-sampling table.
#pragma once

#include <vector>

#include "bvh/bvh_builder.h"
#include "cl/device.h"
#include "scene/scene.h"

namespace swell {

// The light-sampling table: every emissive triangle, chosen with probability proportional to
// its power (area times the luminance of its emitted radiance, as pbrt's PowerLightSampler).
// Also sets ShadingTriangle::light_pdf_area for MIS.
std::vector<Emitter> build_emitter_table(const Scene& scene,
                                         std::vector<ShadingTriangle>& triangles);

// The triangles as shading reads them; with `normals`, the vertex normals of every triangle that
// is not flat are appended there and indexed by ShadingTriangle::normals.
std::vector<ShadingTriangle> shading_triangles(const Scene& scene,
                                               std::vector<VertexNormals>* normals = nullptr);
::Material device_material(const SceneMaterial& m);
std::vector<::Material> device_materials(const Scene& scene);

struct DeviceScene {
  DeviceScene(const DeviceContext& device, const Scene& scene, const Bvh& bvh);
  cl::Buffer nodes, blocks, triangles, materials, emitters, normals;
  int num_emitters = 0;
  size_t bytes = 0;  // device memory held by the scene
  // Every triangle's material is SWELL_KIND_DIFFUSE: the wavefront needs no sort by material.
  bool all_diffuse = true;
};

}  // namespace swell
