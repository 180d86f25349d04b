// any_of4/8/16: whether any lane of a mask vector (-1 or 0 per lane) is set, by a tree of ORs and
// one sign test.
//
// OpenCL's any() does the same, but PoCL 3.1 lowers it on an int8 to a chain of four tests on
// pairs of lanes, each a branch that exits early. Those branches depend on the data (which of a
// block's triangles a ray hits, which of the paths of a work-item sample a light) and mispredict:
// in `intersect` on the Cornell box, perf put about a fifth of the kernel's samples on that chain
// (part of it the wait for the mask itself). The OR tree, which LLVM turns into one vmovmskps, has
// no branch but the one on its result.
#ifndef SWELL_MASK_ANY_H
#define SWELL_MASK_ANY_H

#include "force_inline.h"

SWELL_INLINE bool any_of4(int4 m) {
  int2 m2 = m.lo | m.hi;
  return (m2.x | m2.y) < 0;
}

SWELL_INLINE bool any_of8(int8 m) {
  return any_of4(m.lo | m.hi);
}

SWELL_INLINE bool any_of16(int16 m) {
  return any_of8(m.lo | m.hi);
}

// count_of4/8/16: the number of lanes set in a mask vector, by a tree of adds (each set lane is
// -1).
SWELL_INLINE uint count_of4(int4 m) {
  int2 m2 = m.lo + m.hi;
  return (uint)(-(m2.x + m2.y));
}

SWELL_INLINE uint count_of8(int8 m) {
  return count_of4(m.lo + m.hi);
}

SWELL_INLINE uint count_of16(int16 m) {
  return count_of8(m.lo + m.hi);
}

#endif  // SWELL_MASK_ANY_H
