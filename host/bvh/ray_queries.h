// Ray queries on the host: a brute-force loop over all triangles and a traversal of the device
// BVH layout. The tests compare the kernels against both; swell itself traces on the device.
#pragma once

#include <glm/glm.hpp>
#include <vector>

#include "bvh/bvh_builder.h"
#include "scene/scene.h"

namespace swell {

struct HostHit {
  float t = std::numeric_limits<float>::infinity();
  int prim = -1;
  float b1 = 0.0f, b2 = 0.0f;
};

// The watertight test of Woop, Benthin and Wald (JCGT 2013), scalar, as the kernel does it per
// lane: a hit with 0 < t < tmax, or prim = -1.
HostHit intersect_triangle(const glm::vec3& o, const glm::vec3& d, const glm::vec3& v0,
                           const glm::vec3& v1, const glm::vec3& v2, float tmax);

HostHit closest_hit_brute_force(const std::vector<Triangle>& triangles, const glm::vec3& o,
                                const glm::vec3& d, float tmax);
bool any_hit_brute_force(const std::vector<Triangle>& triangles, const glm::vec3& o,
                         const glm::vec3& d, float tmax);

// Traversal of the flattened SWELL_BVH_WIDTH-wide BVH (the kernels' layout) on the host.
HostHit closest_hit_bvh(const Bvh& bvh, const glm::vec3& o, const glm::vec3& d, float tmax);
bool any_hit_bvh(const Bvh& bvh, const glm::vec3& o, const glm::vec3& d, float tmax);

}  // namespace swell
