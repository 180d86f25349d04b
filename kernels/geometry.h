// Small geometric helpers shared by the kernels.
#ifndef SWELL_GEOMETRY_H
#define SWELL_GEOMETRY_H

inline float3 load_float3(const __global float* p) {
  return (float3)(p[0], p[1], p[2]);
}
inline float3 load_float3_constant(const __constant float* p) {
  return (float3)(p[0], p[1], p[2]);
}

inline float max_component(float3 v) {
  return fmax(v.x, fmax(v.y, v.z));
}

// Moves a surface point off the surface, to the side of normal n, far enough that a ray leaving
// from it cannot hit the surface it lies on (nor a coplanar twin of it), and no further.
// Wachter and Binder, "A Fast and Robust Method for Avoiding Self-Intersection", Ray Tracing
// Gems (2019), chapter 6: the offset is a fixed number of float ULPs of each coordinate, so it
// scales with the magnitude of the position (where rounding error lives), with a small absolute
// offset near the origin where ULPs become tiny.
inline float3 offset_ray_origin(float3 p, float3 n) {
  const float origin = 1.0f / 32.0f;
  const float float_scale = 1.0f / 65536.0f;
  const float int_scale = 256.0f;
  int3 of_i = convert_int3(int_scale * n);
  float3 p_i = (float3)(as_float(as_int(p.x) + (p.x < 0.0f ? -of_i.x : of_i.x)),
                        as_float(as_int(p.y) + (p.y < 0.0f ? -of_i.y : of_i.y)),
                        as_float(as_int(p.z) + (p.z < 0.0f ? -of_i.z : of_i.z)));
  return (float3)(fabs(p.x) < origin ? p.x + float_scale * n.x : p_i.x,
                  fabs(p.y) < origin ? p.y + float_scale * n.y : p_i.y,
                  fabs(p.z) < origin ? p.z + float_scale * n.z : p_i.z);
}

#endif  // SWELL_GEOMETRY_H
