// Queue appends with work-group aggregation, for the kernels that push path slots into queues
// (intersect_sorted.cl: one queue per material kind; the shade kernels: the next bounce's queue and
// the shadow queue).
//
// Each work-item gets its position within the group, then one work-item per group reserves the
// group's ranges with a single global atomic per queue. This replaces one contended global atomic
// per item (measured 4.6-35 ms for 786k items on PoCL, vs a stable 5 ms:
// shared/notes/wavefront-on-pocl.md; in swell the shade kernel ran 1.8x slower with per-item
// atomics). Every work-item of the group must call it (it has barriers), with the number of
// entries it pushes to each of the n queues; counts[q] is queue q's size in global memory.
// Returns the position of its first entry in each queue in index[q].
//
// The positions within the group come from local atomics on a GPU, where they are cheap. On a CPU
// (SWELL_GROUP_APPEND_SERIAL, set by the host for CPU devices) a work-group is one thread running
// its work-items in turn, so one of them adds up the group's counts in a plain loop instead: each
// local atomic was a locked instruction there, and the loop made `shade` 10-15% faster (PoCL).
//
// group_scratch holds SWELL_MAX_QUEUES uints per work-item (the host sizes it so), group_base
// SWELL_MAX_QUEUES.
#ifndef SWELL_QUEUE_APPEND_H
#define SWELL_QUEUE_APPEND_H

#include "shared/device_types.h"

#ifndef SWELL_GROUP_APPEND_SERIAL
#define SWELL_GROUP_APPEND_SERIAL 0
#endif

inline void queue_append(uint n, const uint* pushes, __global uint* counts,
                         __local uint* group_scratch, __local uint* group_base, uint* index) {
  uint lid = get_local_id(0);
#if SWELL_GROUP_APPEND_SERIAL
  // group_scratch[i * SWELL_MAX_QUEUES + q]: work-item i's pushes to queue q, then the pushes of
  // the work-items before it: an exclusive prefix sum.
  for (uint q = 0; q < n; ++q) group_scratch[lid * SWELL_MAX_QUEUES + q] = pushes[q];
  barrier(CLK_LOCAL_MEM_FENCE);
  if (lid == 0) {
    uint sum[SWELL_MAX_QUEUES] = {0, 0, 0};
    for (uint k = 0; k < get_local_size(0); ++k) {
      for (uint q = 0; q < n; ++q) {
        uint p = group_scratch[k * SWELL_MAX_QUEUES + q];
        group_scratch[k * SWELL_MAX_QUEUES + q] = sum[q];
        sum[q] += p;
      }
    }
    for (uint q = 0; q < n; ++q) {
      if (sum[q] > 0) group_base[q] = atomic_add(&counts[q], sum[q]);
    }
  }
  barrier(CLK_LOCAL_MEM_FENCE);
  for (uint q = 0; q < n; ++q) index[q] = group_base[q] + group_scratch[lid * SWELL_MAX_QUEUES + q];
#else
  // group_scratch[q] counts the group's pushes to queue q.
  if (lid == 0) {
    for (uint q = 0; q < n; ++q) group_scratch[q] = 0;
  }
  barrier(CLK_LOCAL_MEM_FENCE);
  uint local_index[SWELL_MAX_QUEUES];
  for (uint q = 0; q < n; ++q) {
    local_index[q] = pushes[q] > 0 ? atomic_add(&group_scratch[q], pushes[q]) : 0;
  }
  barrier(CLK_LOCAL_MEM_FENCE);
  if (lid == 0) {
    for (uint q = 0; q < n; ++q) {
      if (group_scratch[q] > 0) group_base[q] = atomic_add(&counts[q], group_scratch[q]);
    }
  }
  barrier(CLK_LOCAL_MEM_FENCE);
  for (uint q = 0; q < n; ++q) index[q] = group_base[q] + local_index[q];
#endif
}

#endif  // SWELL_QUEUE_APPEND_H
