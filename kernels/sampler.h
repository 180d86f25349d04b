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
//                from the pixel, the pair and the coordinate. The 1D dimensions (light choice,
//                roulette, lobe, Fresnel) are the scrambled van der Corput of their own shuffled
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

// ceil(log2(n)) for n >= 1 (a loop on a frame constant: the same for every lane).
SWELL_INLINE int sampler_ceil_log2(uint n) {
  int l = 0;
  while (l < 32 && ((uint)1 << l) < n) ++l;
  return l;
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

// The second dimension of the Sobol sequence at index i, as a 32-bit binary fraction: its
// generator matrix is Pascal's triangle mod 2, whose column k (bit k of the index, from the top
// fraction bit down) is the previous column xor itself shifted by one.
SWELL_INLINE lane_uint qmc_sobol_second(lane_uint i) {
  lane_uint r = (lane_uint)(0u);
  uint v = 0x80000000u;
  for (int k = 0; k < 32; ++k) {
    r ^= ((lane_uint)(0u) - ((i >> k) & 1u)) & v;
    v ^= v >> 1;
  }
  return r;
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
    lane_uint h = hash_u32(higher ^ dim_seed ^ ((uint)shift * 0x9e3779b1u));
    // Fisher-Yates on (0 1 2 3), the four 2-bit fields of w: swap field f with field j, j
    // uniform in 0..f (bits 0-1 of h; bits 8-23 mod 3, within 2^-16 of uniform; bit 31).
    lane_uint w = (lane_uint)(0xe4u);
#define SWELL_SWAP_FIELDS(f, j)                                       \
  {                                                                   \
    lane_uint a = (w >> (2u * (f))) & 3u, b = (w >> (2u * (j))) & 3u; \
    w ^= ((a ^ b) << (2u * (f))) | ((a ^ b) << (2u * (j)));           \
  }
    SWELL_SWAP_FIELDS(1u, h >> 31);
    SWELL_SWAP_FIELDS(2u, ((h >> 8) & 0xffffu) % 3u);
    SWELL_SWAP_FIELDS(3u, h & 3u);
#undef SWELL_SWAP_FIELDS
    index |= ((w >> (2u * digit)) & 3u) << shift;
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

// The number in [0, 1) that dimension `dimension` of `bounce` (-1: the camera) draws for sample
// `sample` of the pixel with sampler_pixel_id `pixel`, by fc->sampler. `dimension` is a constant
// at every call.
SWELL_INLINE lane_float sampler_uniform(__constant const FrameConstants* fc, lane_uint pixel,
                                        lane_uint sample, int bounce, int dimension) {
  lane_uint seed_hash = hash_u32((lane_uint)(fc->seed));
  if (fc->sampler == SWELL_SAMPLER_INDEPENDENT) {
    // path_key(seed, pixel, sample), at this width.
    return rng_uniform(hash_u32(hash_u32(seed_hash ^ pixel) ^ sample),
                       rng_counter(bounce, dimension));
  }
  int first = sampler_pair_first(bounce, dimension);
  int coordinate = dimension - first;  // 0 or 1 within the pair (0 for a 1D dimension)
  uint c = 4u * rng_counter(bounce, first);
  lane_uint index, scramble_seed;
  if (fc->sampler == SWELL_SAMPLER_SOBOL) {
    lane_uint pixel_key = hash_u32(seed_hash ^ pixel);
    index = qmc_owen_scramble(sample, hash_u32(pixel_key ^ hash_u32((lane_uint)(c))));
    scramble_seed = hash_u32(pixel_key ^ hash_u32((lane_uint)(c + 1u + (uint)coordinate)));
  } else {
    index = qmc_zsobol_index(fc, pixel, sample, hash_u32(seed_hash ^ hash_u32((lane_uint)(c))));
    scramble_seed = hash_u32(seed_hash ^ hash_u32((lane_uint)(c + 1u + (uint)coordinate)));
  }
  lane_uint bits = coordinate == 0 ? qmc_reverse_bits(index) : qmc_sobol_second(index);
  return lane_convert_float(qmc_owen_scramble(bits, scramble_seed) >> 8) * 0x1.0p-24f;
}
