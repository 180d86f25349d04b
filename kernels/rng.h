// Counter-based random numbers.
//
// Every random number is a pure function of (seed, pixel, sample, bounce, dimension), so the image
// does not depend on the order in which paths are processed: the same seed on the same device
// gives a bit-identical image whatever the wavefront size, and a resumed render continues exactly.
//
// Written for a lane width (lanes.h); included by shading.h once per width, so no include guard.
// swell: expanded at every include

// "lowbias32" integer hash (Chris Wellons, hash-prospector, 2018): a bijection on 32-bit
// integers with very low avalanche bias. Being a bijection, distinct samples of one pixel always
// get distinct keys.
inline lane_uint hash_u32(lane_uint x) {
  x ^= x >> 16;
  x *= 0x7feb352dU;
  x ^= x >> 15;
  x *= 0x846ca68bU;
  x ^= x >> 16;
  return x;
}

// A uniform float in [0, 1): the top 24 bits of the hash, so every value is exact in float.
// The counter (rng_counter_at) is per lane: the paths a work-item shades can be at different
// bounces (path regeneration, host/render/renderer.cpp).
inline lane_float rng_uniform(lane_uint key, lane_uint counter) {
  return lane_convert_float(hash_u32(key ^ hash_u32(counter)) >> 8) * 0x1.0p-24f;
}

// Counter of a random dimension at each lane's bounce: camera dimensions use bounce -1.
inline lane_uint rng_counter_at(lane_int bounce, lane_int dimension) {
  return lane_as_uint((bounce + 1) * SWELL_RNG_DIMS_PER_BOUNCE + dimension);
}

#if SWELL_LANES == 1
// The key of one path: one sample of one pixel.
inline uint path_key(uint seed, uint pixel, uint sample) {
  return hash_u32(hash_u32(hash_u32(seed) ^ pixel) ^ sample);
}

// Counter of a random dimension: camera dimensions use bounce -1 (rng_counter_at of one path).
inline uint rng_counter(int bounce, int dimension) {
  return rng_counter_at(bounce, dimension);
}
#endif
