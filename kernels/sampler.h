// Samplers: the numbers a path's random dimensions draw (--sampler, FrameConstants::sampler).
//
// Every number is a pure function of (seed, pixel, sample index within the pixel, bounce,
// dimension), whatever the sampler, so films stay bit-identical across the two integrators, the
// lane widths, any split of the sample index space into batches, and checkpoint/resume.
//
//   independent  rng_uniform(path_key(seed, pixel, sample), rng_counter(bounce, dimension)): a
//                hash per number (rng.h).
//   sobol        padded Owen-scrambled Sobol (Burley, "Practical Hash-based Owen Scrambling",
//                JCGT 9(4), 2020; pbrt-v4's PaddedSobolSampler follows it). Each 2D pair of a
//                bounce (camera x/y; light u/v; bsdf u/v) is the first two dimensions of the Sobol
//                sequence (van der Corput and Sobol's second dimension) at a per-pixel, per-pair
//                shuffled sample index; each coordinate is then Owen-scrambled with a seed hashed
//                from the pixel, the pair and the coordinate. The 1D dimensions (roulette,
//                lobe, Fresnel) are the scrambled van der Corput of their own shuffled
//                index. The shuffle (a nested uniform scramble of the index) maps the first 2^k
//                samples to an aligned block of 2^k Sobol indices, so they form a (0,k,2)-net in
//                every pair (and are stratified in every 1D dimension).
//   zsobol       Ahmed and Wonka, "Screen-Space Blue-Noise Diffusion of Monte Carlo Sampling
//                Error via Hierarchical Ordering of Pixels", SIGGRAPH Asia 2020, in the form of
//                pbrt-v4's ZSobolSampler: one Sobol sequence over the whole image, sample s of
//                pixel (x, y) at index morton(x, y) * 2^log2_spp + s, whose base-4 digits are
//                permuted by a hash of the digits above them and of the dimension. Pixels close
//                on screen get close sections of the sequence, so their errors come out as blue
//                noise. The scrambling seeds are per dimension, not per pixel.
//
// The bits of a Sobol point are 32-bit binary fractions; a number keeps the top 24 of them, so it
// is exact in float and never 1.0 (as rng_uniform). The (0,2)-net property survives that for
// nets of up to 2^24 points.
//
// zsobol's index is 32 bits: exact while 2 * ceil(log2(max(width, height))) + log2_spp <= 32
// (e.g. 1024 x 1024 at up to 4096 spp). Beyond that the top bits of the Morton code wrap, and
// some distant pixels share their points (correlated, still unbiased).
//
// Written for a lane width (lanes.h); included by shading.h once per width, so no include guard.
// Only integer operations, so every width gives the same bits.
// swell: expanded at every include

#if SWELL_LANES == 1
// The first dimension of the 2D pair that dimension `dimension` of `bounce` belongs to (the
// dimension itself for a 1D dimension); the camera's two dimensions are bounce -1's pair.
SWELL_INLINE int sampler_pair_first(int bounce, int dimension) {
  if (bounce < 0) return SWELL_RNG_CAMERA_X;
  if (dimension == SWELL_RNG_LIGHT_V) return SWELL_RNG_LIGHT_U;
  if (dimension == SWELL_RNG_BSDF_V) return SWELL_RNG_BSDF_U;
  return dimension;
}

// ceil(log2(n)) for n >= 1.
SWELL_INLINE int sampler_ceil_log2(uint n) {
  return n <= 1u ? 0 : 32 - (int)clz(n - 1u);
}

// hash_u32 of a value that is the same for every lane (a frame constant, a counter), under a name
// the wide code does not rename, so it is hashed once and not once per lane.
SWELL_INLINE uint sampler_hash(uint x) {
  return hash_u32(x);
}
#endif

// x with its 32 bits in reverse order.
SWELL_INLINE lane_uint qmc_reverse_bits(lane_uint x) {
  x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
  x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
  x = ((x >> 4) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4);
  x = ((x >> 8) & 0x00ff00ffu) | ((x & 0x00ff00ffu) << 8);
  return (x >> 16) | (x << 16);
}

// The second dimension of the Sobol sequence at index i, as a 32-bit binary fraction with its bits
// in reverse order (bit j is the fraction's 2^-(j+1) digit), the order Owen scrambling works in.
// Its generator matrix is Pascal's triangle mod 2: index bit k sets fraction digit j when C(k, j)
// is odd, which by Lucas' theorem is when the bits of j are a subset of those of k. So digit j is
// the parity of the index bits k that are supersets of j: a superset-sum (zeta) transform over
// GF(2), five butterfly steps of a shift and an xor each, where a loop over the 32 columns took
// 128 operations.
SWELL_INLINE lane_uint qmc_sobol_second_reversed(lane_uint i) {
  i ^= (i >> 1) & 0x55555555u;
  i ^= (i >> 2) & 0x33333333u;
  i ^= (i >> 4) & 0x0f0f0f0fu;
  i ^= (i >> 8) & 0x00ff00ffu;
  i ^= (i >> 16) & 0x0000ffffu;
  return i;
}

// Burley's hash-based Owen scrambling (JCGT 2020, sec. 3, after Laine and Karras 2011): a
// permutation of x in which each bit depends only on itself and the bits below it, with
// Burley's constants. Applied to bit-reversed fractions it is a nested uniform scramble.
SWELL_INLINE lane_uint qmc_laine_karras(lane_uint x, lane_uint seed) {
  x += seed;
  x ^= x * 0x6c50b47cu;
  x ^= x * 0xb82f1e52u;
  x ^= x * 0xc7afe638u;
  x ^= x * 0x8d22f6e6u;
  return x;
}

// Nested uniform (Owen) scramble of the binary fraction x: each bit flipped by a hash of the
// bits above it.
SWELL_INLINE lane_uint qmc_owen_scramble(lane_uint x, lane_uint seed) {
  return qmc_reverse_bits(qmc_laine_karras(qmc_reverse_bits(x), seed));
}

// Bits 0..15 of x spread to the even bits.
SWELL_INLINE lane_uint qmc_spread_bits(lane_uint x) {
  x &= 0x0000ffffu;
  x = (x | (x << 8)) & 0x00ff00ffu;
  x = (x | (x << 4)) & 0x0f0f0f0fu;
  x = (x | (x << 2)) & 0x33333333u;
  x = (x | (x << 1)) & 0x55555555u;
  return x;
}

// zsobol's Sobol index of sample `sample` of the pixel whose Morton (Z-order) index in the image
// padded to a power-of-two square is `morton`, for the dimension with seed `dim_seed`: morton times
// 2^log2_spp, plus the sample; its base-4 digits (from the bottom when log2_spp is even, above a
// base-2 digit when it is odd) each permuted by one of the 24 permutations of 4, chosen by a hash
// of the digits above, the digit's place and the dimension (Ahmed and Wonka 2020, sec. 4; the
// layout of pbrt-v4's ZSobolSampler::GetSampleIndex). A bijection that maps every aligned block
// of 4^j indices (2^j for the bottom base-2 digit) onto another.
SWELL_INLINE lane_uint qmc_zsobol_index(__constant const FrameConstants* fc, lane_uint morton,
                                        lane_uint sample, lane_uint dim_seed) {
  int log2_res = sampler_ceil_log2((uint)max(fc->width, fc->height));
  int log2_spp = fc->log2_spp;
  lane_uint m = (morton << log2_spp) | sample;
  int bits = min(2 * log2_res + log2_spp, 32);
  int odd = log2_spp & 1;
  int digits = (bits - odd) / 2;
  int top = odd + 2 * digits;  // bits at and above `top` are kept as they are
  lane_uint index = (lane_uint)(0u);
  if (top < 32) index = (m >> top) << top;
  for (int i = digits - 1; i >= 0; --i) {
    int shift = odd + 2 * i;
    lane_uint digit = (m >> shift) & 3u;
    lane_uint higher = (lane_uint)(0u);
    if (shift + 2 < 32) higher = m >> (shift + 2);
    lane_uint h = hash_u32(higher ^ (dim_seed ^ ((uint)shift * 0x9e3779b1u)));
    // A uniform one of the 24 permutations of the digit's four values, applied to this digit
    // only. Seen as vectors of GF(2)^2, every permutation of them is one affine map d -> M d ^ a
    // (S4 is the Klein group of the 4 translations, then the 6 invertible matrices that fix 0),
    // and each M is R^i T^j: T swaps the two bits (j: bit 2 of h), R (i: bits 16-31 of h, times
    // 3, within 2^-16 of uniform) is 1 -> 2 -> 3 -> 1, looked up in a 24-bit table whose byte i
    // holds R^i's four 2-bit images. a: bits 0-1 of h.
    lane_uint swap = ((digit ^ (digit >> 1)) & (h >> 2)) & 1u;
    lane_uint t = digit ^ (swap | (swap << 1));
    lane_uint i_rot = ((h >> 16) * 3u) >> 16;
    lane_uint permuted = (((lane_uint)(0x9c78e4u) >> ((i_rot << 3) | (t << 1))) & 3u) ^ (h & 3u);
    index |= permuted << shift;
  }
  if (odd) index |= (m & 1u) ^ (hash_u32((m >> 1) ^ dim_seed) & 1u);
  return index;
}

#if SWELL_LANES == 1
// What a path keeps of its pixel for the sampler (PathState::pixel_id, the path-key buffer's x):
// the pixel index y * width + x, or for zsobol its Morton code (computed once, at the camera).
SWELL_INLINE uint sampler_pixel_id(__constant const FrameConstants* fc, uint pixel) {
  if (fc->sampler != SWELL_SAMPLER_ZSOBOL) return pixel;
  uint x = pixel % (uint)fc->width, y = pixel / (uint)fc->width;
  return qmc_spread_bits(x) | (qmc_spread_bits(y) << 1);
}
#endif

// rng.h's path_key(seed, pixel, sample) at this width: the key of the independent sampler's hashes.
SWELL_INLINE lane_uint sampler_path_key(__constant const FrameConstants* fc, lane_uint pixel,
                                        lane_uint sample) {
  return hash_u32(hash_u32((lane_uint)(sampler_hash(fc->seed)) ^ pixel) ^ sample);
}

// The Sobol index at which a sample of the pixel with sampler_pixel_id `pixel` takes its point in
// the 2D pair (or 1D dimension) whose first dimension has counter c (rng_counter), for the sobol
// or zsobol sampler; *key is what the scramble seeds of the point's coordinates hash. Both
// coordinates of a pair share it, so sampler_uniform2 computes it once.
SWELL_INLINE lane_uint sampler_sobol_index(__constant const FrameConstants* fc, lane_uint pixel,
                                           lane_uint sample, lane_uint c, lane_uint* key) {
  uint seed_hash = sampler_hash(fc->seed);
  if (fc->sampler == SWELL_SAMPLER_SOBOL) {
    lane_uint pixel_key = hash_u32((lane_uint)(seed_hash) ^ pixel);
    *key = pixel_key;
    return qmc_owen_scramble(sample, hash_u32(pixel_key ^ hash_u32(c)));
  }
  *key = (lane_uint)(seed_hash);
  return qmc_zsobol_index(fc, pixel, sample, hash_u32((lane_uint)(seed_hash) ^ hash_u32(c)));
}

// Coordinate `coordinate` (0 or 1) of the Sobol point at `index`, Owen-scrambled with a seed hashed
// from `key` and the pair's counter c, as a number in [0, 1): the top 24 bits of the fraction.
SWELL_INLINE lane_float sampler_sobol_coordinate(lane_uint index, lane_uint key, lane_uint c,
                                                 lane_int coordinate) {
  lane_uint scramble_seed = hash_u32(key ^ hash_u32(c + 1u + lane_as_uint(coordinate)));
  // The first dimension (van der Corput) is the index with its bits reversed, so in reverse
  // order it is the index itself.
  lane_uint reversed = select(qmc_sobol_second_reversed(index), index, coordinate == 0);
  // qmc_owen_scramble of the fraction, whose reversed bits are already at hand.
  lane_uint bits = qmc_reverse_bits(qmc_laine_karras(reversed, scramble_seed));
  return lane_convert_float(bits >> 8) * 0x1.0p-24f;
}

// The number in [0, 1) that dimension `dimension` of `bounce` (-1: the camera, at width 1 only)
// draws for sample `sample` of the pixel with sampler_pixel_id `pixel`, by fc->sampler. The bounce
// is per lane: the paths of a work-item can be at different bounces (path regeneration); the
// hashes of the dimension's counter that were once per work-item are per lane since, which costs
// a vector hash where there was a scalar one. `dimension` is a constant at every call.
SWELL_INLINE lane_float sampler_uniform(__constant const FrameConstants* fc, lane_uint pixel,
                                        lane_uint sample, lane_int bounce, int dimension) {
  if (fc->sampler == SWELL_SAMPLER_INDEPENDENT) {
    return rng_uniform(sampler_path_key(fc, pixel, sample), rng_counter_at(bounce, dimension));
  }
#if SWELL_LANES == 1
  int first = sampler_pair_first(bounce, dimension);
#else
  // Per lane: the camera's (bounce -1) pairs differ from a path vertex's.
  lane_int first = select((lane_int)(sampler_pair_first(0, dimension)),
                          (lane_int)(sampler_pair_first(-1, dimension)), bounce < 0);
#endif
  lane_uint c = 4u * rng_counter_at(bounce, first);
  lane_uint key;
  lane_uint index = sampler_sobol_index(fc, pixel, sample, c, &key);
  return sampler_sobol_coordinate(index, key, c, dimension - first);
}

// The two numbers of the 2D pair whose first dimension is `first` (SWELL_RNG_CAMERA_X,
// SWELL_RNG_LIGHT_U or SWELL_RNG_BSDF_U) of `bounce`: the same bits as sampler_uniform of `first`
// and `first + 1`, with the pair's Sobol index computed once.
SWELL_INLINE void sampler_uniform2(__constant const FrameConstants* fc, lane_uint pixel,
                                   lane_uint sample, lane_int bounce, int first, lane_float* u,
                                   lane_float* v) {
  if (fc->sampler == SWELL_SAMPLER_INDEPENDENT) {
    lane_uint key = sampler_path_key(fc, pixel, sample);
    *u = rng_uniform(key, rng_counter_at(bounce, first));
    *v = rng_uniform(key, rng_counter_at(bounce, first + 1));
    return;
  }
  lane_uint c = 4u * rng_counter_at(bounce, first);
  lane_uint key;
  lane_uint index = sampler_sobol_index(fc, pixel, sample, c, &key);
  *u = sampler_sobol_coordinate(index, key, c, 0);
  *v = sampler_sobol_coordinate(index, key, c, 1);
}
