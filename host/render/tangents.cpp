#include "render/tangents.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>

#include <glm/glm.hpp>

namespace swell {
namespace {

// The normal a vertex's tangent frame is built on: its vertex normal, else the face's.
glm::vec3 frame_normal(const Triangle& t, int k, const glm::vec3& face) {
  return t.has_normals ? glm::normalize(t.n[k]) : face;
}

// A unit vector orthogonal to n (Duff et al. 2017's branchless basis), for a degenerate tangent.
glm::vec3 any_tangent(const glm::vec3& n) {
  const float s = std::copysign(1.0f, n.z);
  const float a = -1.0f / (s + n.z);
  return glm::vec3(1.0f + s * n.x * n.x * a, s * n.x * n.y * a, -s * n.x);
}

}  // namespace

std::vector<glm::vec4> generated_tangents(const std::vector<Triangle>& triangles) {
  // A vertex is shared by the corners with the same position, normal, uv and handedness (the sign
  // of the triangle's uv area): MikkTSpace splits vertices of opposite handedness too.
  using Key = std::array<float, 9>;
  std::map<Key, size_t> vertex_of;
  std::vector<glm::vec3> sum_t, sum_b;
  std::vector<size_t> corner(triangles.size() * 3, 0);
  for (size_t i = 0; i < triangles.size(); ++i) {
    const Triangle& t = triangles[i];
    if (!t.has_uvs) continue;
    const glm::vec3 e1 = t.v[1] - t.v[0], e2 = t.v[2] - t.v[0];
    const glm::vec3 face = glm::normalize(glm::cross(e1, e2));
    const glm::vec2 d1 = t.uv[1] - t.uv[0], d2 = t.uv[2] - t.uv[0];
    const float det = d1.x * d2.y - d2.x * d1.y;
    glm::vec3 dpdu(0.0f), dpdv(0.0f);
    if (std::fabs(det) > 1e-20f) {
      dpdu = (e1 * d2.y - e2 * d1.y) / det;
      dpdv = (e2 * d1.x - e1 * d2.x) / det;
    }
    const float lu = glm::length(dpdu), lv = glm::length(dpdv);
    if (lu > 0.0f && std::isfinite(lu)) dpdu /= lu;
    if (lv > 0.0f && std::isfinite(lv)) dpdv /= lv;
    for (int k = 0; k < 3; ++k) {
      const glm::vec3 n = frame_normal(t, k, face);
      const Key key{t.v[k].x,  t.v[k].y,  t.v[k].z,
                    n.x,       n.y,       n.z,
                    t.uv[k].x, t.uv[k].y, det < 0.0f ? -1.0f : 1.0f};
      auto [it, added] = vertex_of.try_emplace(key, sum_t.size());
      if (added) {
        sum_t.emplace_back(0.0f);
        sum_b.emplace_back(0.0f);
      }
      corner[i * 3 + static_cast<size_t>(k)] = it->second;
      // The corner's angle weighs its triangle's contribution.
      const glm::vec3 a = t.v[(k + 1) % 3] - t.v[k], b = t.v[(k + 2) % 3] - t.v[k];
      const float la = glm::length(a), lb = glm::length(b);
      float angle = 0.0f;
      if (la > 0.0f && lb > 0.0f) {
        angle = std::acos(std::clamp(glm::dot(a, b) / (la * lb), -1.0f, 1.0f));
      }
      // Each triangle's dp/du made orthogonal to the vertex normal before summing, as MikkTSpace.
      const glm::vec3 pu = dpdu - n * glm::dot(n, dpdu), pv = dpdv - n * glm::dot(n, dpdv);
      const float lpu = glm::length(pu), lpv = glm::length(pv);
      if (lpu > 0.0f) sum_t[it->second] += pu * (angle / lpu);
      if (lpv > 0.0f) sum_b[it->second] += pv * (angle / lpv);
    }
  }
  std::vector<glm::vec4> out(triangles.size() * 3, glm::vec4(0.0f));
  for (size_t i = 0; i < triangles.size(); ++i) {
    const Triangle& t = triangles[i];
    if (!t.has_uvs) continue;
    const glm::vec3 face = glm::normalize(glm::cross(t.v[1] - t.v[0], t.v[2] - t.v[0]));
    for (int k = 0; k < 3; ++k) {
      const size_t v = corner[i * 3 + static_cast<size_t>(k)];
      const glm::vec3 n = frame_normal(t, k, face);
      glm::vec3 tangent = sum_t[v] - n * glm::dot(n, sum_t[v]);
      const float len = glm::length(tangent);
      tangent = len > 1e-12f && std::isfinite(len) ? tangent / len : any_tangent(n);
      const float w = glm::dot(glm::cross(n, tangent), sum_b[v]) < 0.0f ? -1.0f : 1.0f;
      out[i * 3 + static_cast<size_t>(k)] = glm::vec4(tangent, w);
    }
  }
  return out;
}

std::vector<VertexTangents> vertex_tangents(const Scene& scene, const std::vector<::Material>& mats,
                                            const std::vector<ShadingTriangle>& tris,
                                            std::vector<TriangleUVs>& uvs) {
  std::vector<VertexTangents> out;
  bool any = false;
  for (size_t i = 0; i < tris.size(); ++i) {
    any = any || (tris[i].uvs >= 0 &&
                  mats[static_cast<size_t>(scene.triangles[i].material)].normal_texture >= 0);
  }
  if (!any) return out;
  const std::vector<glm::vec4> generated = generated_tangents(scene.triangles);
  for (size_t i = 0; i < tris.size(); ++i) {
    const Triangle& t = scene.triangles[i];
    if (tris[i].uvs < 0 || mats[static_cast<size_t>(t.material)].normal_texture < 0) continue;
    uvs[static_cast<size_t>(tris[i].uvs)].tangents = static_cast<int>(out.size());
    VertexTangents vt{};
    float* dst[3] = {vt.t0, vt.t1, vt.t2};
    for (int k = 0; k < 3; ++k) {
      const glm::vec4 g = t.has_tangents ? t.tangent[k] : generated[i * 3 + static_cast<size_t>(k)];
      for (int a = 0; a < 4; ++a) dst[k][a] = g[a];
    }
    out.push_back(vt);
  }
  return out;
}

}  // namespace swell
