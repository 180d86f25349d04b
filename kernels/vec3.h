// 3-vectors of lanes (lanes.h): float3 at width 1, three floatN at width N, with the operations
// the shading code uses. Written out per component in the same order at every width, so the
// wide `shade` kernel and the megakernel get bit-identical results.
//
// Included by shading.h once per lane width; no include guard.
// swell: expanded at every include

#if SWELL_LANES == 1
inline float3 v3(float x, float y, float z) {
  return (float3)(x, y, z);
}
#else
typedef struct Vec3 {
  lane_float x, y, z;
} Vec3;
inline Vec3 v3(lane_float x, lane_float y, lane_float z) {
  Vec3 v = {x, y, z};
  return v;
}
#endif

inline lane_vec3 v3_add(lane_vec3 a, lane_vec3 b) {
  return v3(a.x + b.x, a.y + b.y, a.z + b.z);
}
inline lane_vec3 v3_sub(lane_vec3 a, lane_vec3 b) {
  return v3(a.x - b.x, a.y - b.y, a.z - b.z);
}
// Component-wise product.
inline lane_vec3 v3_mul(lane_vec3 a, lane_vec3 b) {
  return v3(a.x * b.x, a.y * b.y, a.z * b.z);
}
inline lane_vec3 v3_scale(lane_vec3 a, lane_float s) {
  return v3(a.x * s, a.y * s, a.z * s);
}
inline lane_vec3 v3_cross(lane_vec3 a, lane_vec3 b) {
  return v3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
inline lane_float v3_dot(lane_vec3 a, lane_vec3 b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
inline lane_vec3 v3_neg(lane_vec3 a) {
  return v3(-a.x, -a.y, -a.z);
}
// b in the lanes where the mask m is set, a in the others (OpenCL's select).
inline lane_vec3 v3_select(lane_vec3 a, lane_vec3 b, lane_int m) {
  return v3(select(a.x, b.x, m), select(a.y, b.y, m), select(a.z, b.z, m));
}
inline lane_vec3 v3_normalize(lane_vec3 a) {
  return v3_scale(a, 1.0f / sqrt(v3_dot(a, a)));
}
inline lane_float v3_max_component(lane_vec3 v) {
  return fmax(v.x, fmax(v.y, v.z));
}
