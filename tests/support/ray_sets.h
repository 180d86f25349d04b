// The ray sets swell really traces, and swell's kernels tracing them on their own: shared by the
// traversal benchmark against Embree (tests/benchmarks/traversal_bench.cpp) and its test
// (tests/ray_sets_test.cpp).
//
// How the sets are recorded: by running swell's own wavefront for one batch with the renderer's
// record hook (RenderControl::on_traced_rays), which reads back each queue's rays right before
// `intersect` or `shadow` traces them. So the sets are exactly what the renderer traces, in the
// order of its queues (the coherence, or lack of it, that the wavefront hands the kernels), with
// its own ray offsets and shadow-ray lengths; a host re-implementation of raygen and shading
// would have to be kept equal to the kernels by hand, and would test nothing of them.
#pragma once

#include <string>
#include <vector>

#include "bvh/bvh_builder.h"
#include "cl/device.h"
#include "render/renderer.h"
#include "scene/scene.h"

namespace swell::test {

// One batch's recorded launches, in order, and the render's own report of it.
struct RecordedBatch {
  std::vector<TracedRays> launches;
  RenderStats stats;
};

// Renders one batch (settings.spp * pixels must fit settings.paths) with the record hook on.
RecordedBatch record_batch(const DeviceContext& device, const Scene& scene, const Bvh& bvh,
                           const RenderSettings& settings, const Camera& camera);

// A set of rays of one kind, concatenated over the launches it covers.
struct RaySet {
  std::string kind;      // primary, bounce1, later, shadow
  bool any_hit = false;  // shadow rays: occlusion within (0, tmax)
  float tmax = 0.0f;
  std::vector<cl_float4> origin, direction;
  size_t size() const { return origin.size(); }
};

// The sets of a batch: primary (bounce 0 closest hits), bounce1 (the first bounce), later (every
// later bounce the wavefront traces, concatenated) and shadow (every shadow ray); empty sets are
// left out.
std::vector<RaySet> group_ray_sets(const std::vector<TracedRays>& launches);

// What a tracer found for each ray of a set: closest hits (prim < 0 a miss) or occlusion.
struct TraceResult {
  std::vector<int> prim;
  std::vector<float> t;
  std::vector<unsigned char> occluded;
};

// Compares two tracers' answers: a closest hit agrees when the primitive is the same, or when
// both hit at t within `t_tolerance` relative (ties between triangles sharing an edge or
// overlapping); an any-hit answer agrees when it is equal. Returns the disagreeing rays.
size_t count_mismatches(const RaySet& set, const TraceResult& a, const TraceResult& b,
                        float t_tolerance = 1e-4f);

// swell's `intersect` and `shadow` kernels over a set, as the renderer launches them (the same
// program, build options and work-group size), from an identity queue over the set's rays.
class KernelTracer {
 public:
  KernelTracer(const DeviceContext& device, const Bvh& bvh, const std::string& extra_options = "");

  struct Prepared {
    const RaySet* set = nullptr;
    cl::Buffer queue, origin, direction, out, contribution;
    cl::Kernel kernel;
    size_t global = 0;
    // With reordering (tests/kernels/sort_rays.cl): the queue is sorted by ray key into
    // sorted_queue before each traversal, which then runs over it.
    bool reorder = false;
    // And with `gather`, the rays are copied into sorted order too, and the traversal
    // (intersect_sorted, shadow_sorted) reads them in order.
    bool gather = false;
    cl::Buffer keys, buckets, sorted_queue, sorted_origin, sorted_direction;
    cl::Kernel ray_keys, scan_buckets, scatter_rays;
    double last_sort_s = 0.0;  // the sort's share of the last time()
  };
  // Uploads a set once, so its timed launches move no data. With `reorder_bounds`, every launch
  // first sorts the queue by ray key in those bounds, as the renderer would.
  Prepared prepare(const RaySet& set, const Bounds* reorder_bounds = nullptr,
                   bool gather = false) const;
  // One launch (with reordering: the sort's launches, then the traversal); the execution time in
  // seconds of everything launched (OpenCL profiling events).
  double time(Prepared& p) const;
  // One launch, and what it found.
  TraceResult trace(Prepared& p) const;

 private:
  void bind_traversal(Prepared& p) const;

  const DeviceContext& device_;
  cl::Program program_, sort_program_;
  cl::Buffer nodes_, blocks_;
  size_t local_size_;
};

}  // namespace swell::test
