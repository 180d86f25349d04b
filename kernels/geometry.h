// Small geometric helpers shared by the kernels.
//
// Written for a lane width (lanes.h); included by shading.h once per width, so no include guard.
// swell: expanded at every include

#if SWELL_LANES == 1
inline float3 load_float3_constant(const __constant float* p) {
  return (float3)(p[0], p[1], p[2]);
}
#endif

// Moves a surface point off the surface, to the side of normal n, far enough that a ray leaving
// from it cannot hit the surface it lies on (nor a coplanar twin of it), and no further.
// Wachter and Binder, "A Fast and Robust Method for Avoiding Self-Intersection", Ray Tracing
// Gems (2019), chapter 6: the offset is a fixed number of float ULPs of each coordinate, so it
// scales with the magnitude of the position (where rounding error lives), with a small absolute
// offset near the origin where ULPs become tiny. One coordinate p of the point, n of the normal:
inline lane_float offset_coordinate(lane_float p, lane_float n) {
  const float origin = 1.0f / 32.0f;
  const float float_scale = 1.0f / 65536.0f;
  const float int_scale = 256.0f;
  lane_int of_i = lane_convert_int(int_scale * n);
  lane_float p_i = lane_as_float(lane_as_int(p) + select(of_i, -of_i, p < 0.0f));
  return select(p_i, p + float_scale * n, fabs(p) < origin);
}
SWELL_INLINE lane_vec3 offset_ray_origin(lane_vec3 p, lane_vec3 n) {
  return v3(offset_coordinate(p.x, n.x), offset_coordinate(p.y, n.y), offset_coordinate(p.z, n.z));
}
