// Preprocessor helpers shared by the kernels.
#ifndef SWELL_MACROS_H
#define SWELL_MACROS_H

#define SWELL_CAT_(a, b) a##b
#define SWELL_CAT(a, b) SWELL_CAT_(a, b)

// X(component, index) for each lane of a 4-, 8- or 16-wide vector: SWELL_LANES_8(X) is
// X(s0, 0) X(s1, 1) ... X(s7, 7).
#define SWELL_LANES_4(X) X(s0, 0) X(s1, 1) X(s2, 2) X(s3, 3)
#define SWELL_LANES_8(X) SWELL_LANES_4(X) X(s4, 4) X(s5, 5) X(s6, 6) X(s7, 7)
#define SWELL_LANES_16(X) \
  SWELL_LANES_8(X) X(s8, 8) X(s9, 9) X(sa, 10) X(sb, 11) X(sc, 12) X(sd, 13) X(se, 14) X(sf, 15)

#endif  // SWELL_MACROS_H
