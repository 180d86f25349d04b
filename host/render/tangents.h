// Vertex tangents for normal maps: the file's (glTF TANGENT) where it has them, else generated
// from the texture coordinates (docs/materials-and-textures.md, "Tangents").
#pragma once

#include <vector>

#include "render/device_scene.h"
#include "scene/scene.h"

namespace swell {

// The VertexTangents of every triangle that has TriangleUVs (tris[i].uvs >= 0) and whose material
// has a normal map (Material::normal_texture >= 0), appended in triangle order and indexed by
// TriangleUVs::tangents (set here; -1 for the others). A triangle with glTF TANGENT uses them;
// the others get per-vertex tangents generated from positions and uvs: each triangle's
// dp/du and dp/dv (Lengyel, "Computing Tangent Space Basis Vectors for an Arbitrary Mesh",
// 2001), normalised and weighted by the triangle's angle at the vertex (as MikkTSpace weighs
// them), summed over the triangles that share the vertex (same position, normal, uv and
// handedness), made orthogonal to the vertex normal; w is the handedness, the sign of
// dot(cross(N, T), dp/dv).
std::vector<VertexTangents> vertex_tangents(const Scene& scene, const std::vector<::Material>& mats,
                                            const std::vector<ShadingTriangle>& tris,
                                            std::vector<TriangleUVs>& uvs);

// The generated tangents alone, for every triangle with uvs (`tangent` of each vertex: xyz unit,
// w = +-1), whether or not its material needs them: for the tests' comparison with a file's
// TANGENT.
std::vector<glm::vec4> generated_tangents(const std::vector<Triangle>& triangles);

}  // namespace swell
