#include "support/ray_sets.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "cl/kernel_sources.h"
#include "cl/program.h"
#include "render/kernel_args.h"
#include "support/probe.h"
#include "support/test_support.h"

namespace swell::test {

RecordedBatch record_batch(const DeviceContext& device, const Scene& scene, const Bvh& bvh,
                           const RenderSettings& settings, const Camera& camera) {
  const uint64_t samples = static_cast<uint64_t>(settings.width) * settings.height * settings.spp;
  if (samples > settings.paths) {
    throw std::invalid_argument("record_batch: " + std::to_string(samples) +
                                " samples do not fit one batch of " +
                                std::to_string(settings.paths) + " paths");
  }
  RecordedBatch batch;
  RenderControl control;
  control.on_traced_rays = [&](const TracedRays& rays) { batch.launches.push_back(rays); };
  Renderer renderer(device, scene, bvh);
  batch.stats = renderer.render(settings, camera, control).stats;
  return batch;
}

std::vector<RaySet> group_ray_sets(const std::vector<TracedRays>& launches) {
  std::vector<RaySet> sets(4);
  sets[0].kind = "primary";
  sets[1].kind = "bounce1";
  sets[2].kind = "later";
  sets[3].kind = "shadow";
  for (const TracedRays& r : launches) {
    RaySet& s = r.kind == TracedRays::Kind::shadow ? sets[3] : sets[std::min(r.bounce, 2)];
    s.any_hit = r.kind == TracedRays::Kind::shadow;
    s.tmax = r.tmax;
    s.origin.insert(s.origin.end(), r.origin.begin(), r.origin.end());
    s.direction.insert(s.direction.end(), r.direction.begin(), r.direction.end());
  }
  std::erase_if(sets, [](const RaySet& s) { return s.origin.empty(); });
  return sets;
}

size_t count_mismatches(const RaySet& set, const TraceResult& a, const TraceResult& b,
                        float t_tolerance) {
  size_t mismatches = 0;
  for (size_t i = 0; i < set.size(); ++i) {
    if (set.any_hit) {
      mismatches += (a.occluded[i] != 0) != (b.occluded[i] != 0);
      continue;
    }
    if (a.prim[i] == b.prim[i]) continue;
    const bool both_hit = a.prim[i] >= 0 && b.prim[i] >= 0;
    const float scale = std::max(std::fabs(a.t[i]), std::fabs(b.t[i]));
    if (both_hit && std::fabs(a.t[i] - b.t[i]) <= t_tolerance * scale) continue;
    ++mismatches;
  }
  return mismatches;
}

KernelTracer::KernelTracer(const DeviceContext& device, const Bvh& bvh,
                           const std::string& extra_options)
    : device_(device) {
  std::string options = default_build_options();
  if (!extra_options.empty()) options += " " + extra_options;
  program_ = build_program(device, embedded_kernel_files(), "swell.cl", options);
  sort_program_ = build_program(device, kernel_and_probe_files(), "kernels/sort_rays.cl", options);
  nodes_ = cl::Buffer(device.context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                      bvh.nodes.size() * sizeof(BvhNode), const_cast<BvhNode*>(bvh.nodes.data()));
  blocks_ = cl::Buffer(device.context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                       bvh.blocks.size() * sizeof(TriangleBlock),
                       const_cast<TriangleBlock*>(bvh.blocks.data()));
  // The renderer's default work-group size (RenderSettings::local_size 0).
  local_size_ = device.info.is_cpu ? 64 : 128;
}

// Binds p.kernel, the traversal that prepare chose, to p's rays (sorted or not) and output.
void KernelTracer::bind_traversal(Prepared& p) const {
  const cl::Buffer& queue = p.reorder ? p.sorted_queue : p.queue;
  const cl_uint count = static_cast<cl_uint>(p.set->size());
  if (p.gather && p.set->any_hit) {
    SortShadowSortedArgs{.nodes = nodes_,
                         .blocks = blocks_,
                         .queue = queue,
                         .count = count,
                         .sorted_origin = p.sorted_origin,
                         .sorted_direction = p.sorted_direction,
                         .shadow_contribution = p.contribution,
                         .radiance = p.out}
        .set(p.kernel);
  } else if (p.gather) {
    SortIntersectSortedArgs{.nodes = nodes_,
                            .blocks = blocks_,
                            .queue = queue,
                            .count = count,
                            .sorted_origin = p.sorted_origin,
                            .sorted_direction = p.sorted_direction,
                            .hits = p.out}
        .set(p.kernel);
  } else if (p.reorder && p.set->any_hit) {
    SortShadowQueuedArgs{.nodes = nodes_,
                         .blocks = blocks_,
                         .queue = queue,
                         .count = count,
                         .shadow_origin = p.origin,
                         .shadow_direction = p.direction,
                         .shadow_contribution = p.contribution,
                         .radiance = p.out}
        .set(p.kernel);
  } else if (p.set->any_hit) {
    ShadowArgs{.nodes = nodes_,
               .blocks = blocks_,
               .entries = queue,
               .count = count,
               .shadow_origin = p.origin,
               .shadow_direction = p.direction,
               .shadow_contribution = p.contribution,
               .radiance = p.out}
        .set(p.kernel);
  } else {
    IntersectArgs{.nodes = nodes_,
                  .blocks = blocks_,
                  .queue = queue,
                  .count = count,
                  .ray_origin = p.origin,
                  .ray_direction = p.direction,
                  .hits = p.out}
        .set(p.kernel);
  }
}

KernelTracer::Prepared KernelTracer::prepare(const RaySet& set, const Bounds* reorder_bounds,
                                             bool gather) const {
  const size_t n = set.size();
  auto upload = [&](const void* data, size_t bytes) {
    return cl::Buffer(device_.context, CL_MEM_READ_WRITE | CL_MEM_COPY_HOST_PTR, bytes,
                      const_cast<void*>(data));
  };
  std::vector<cl_uint> identity(n);
  for (size_t i = 0; i < n; ++i) identity[i] = static_cast<cl_uint>(i);
  Prepared p;
  p.set = &set;
  p.queue = upload(identity.data(), n * sizeof(cl_uint));
  p.origin = upload(set.origin.data(), n * sizeof(cl_float4));
  p.direction = upload(set.direction.data(), n * sizeof(cl_float4));
  p.out = cl::Buffer(device_.context, CL_MEM_READ_WRITE, n * sizeof(cl_float4));
  p.gather = reorder_bounds != nullptr && gather;
  if (p.gather) {
    p.kernel = cl::Kernel(sort_program_, set.any_hit ? "shadow_sorted" : "intersect_sorted");
  } else if (reorder_bounds != nullptr && set.any_hit) {
    // The renderer's shadow kernel reads its rays in queue order, with no slots to gather from.
    p.kernel = cl::Kernel(sort_program_, "shadow_queued");
  } else {
    p.kernel = cl::Kernel(program_, set.any_hit ? "shadow" : "intersect");
  }
  if (reorder_bounds) {
    // tests/kernels/sort_rays.cl: 8 octants x 2^(3 * 4) origin cells.
    const size_t buckets = 8 << 12;
    p.reorder = true;
    p.keys = cl::Buffer(device_.context, CL_MEM_READ_WRITE, n * sizeof(cl_uint));
    p.sorted_queue = cl::Buffer(device_.context, CL_MEM_READ_WRITE, n * sizeof(cl_uint));
    p.buckets = cl::Buffer(device_.context, CL_MEM_READ_WRITE, buckets * sizeof(cl_uint));
    glm::vec3 e = glm::max(reorder_bounds->extent(), glm::vec3(1e-20f));
    cl_float4 lo{{reorder_bounds->lo.x, reorder_bounds->lo.y, reorder_bounds->lo.z, 0}};
    cl_float4 scale{{16.0f / e.x, 16.0f / e.y, 16.0f / e.z, 0}};
    const cl_uint count = static_cast<cl_uint>(n);
    p.ray_keys = cl::Kernel(sort_program_, "ray_keys");
    SortRayKeysArgs{.queue = p.queue,
                    .count = count,
                    .ray_origin = p.origin,
                    .ray_direction = p.direction,
                    .lo = lo,
                    .origin_scale = scale,
                    .keys = p.keys,
                    .buckets = p.buckets}
        .set(p.ray_keys);
    p.scan_buckets = cl::Kernel(sort_program_, "scan_buckets");
    SortScanBucketsArgs{.buckets = p.buckets}.set(p.scan_buckets);
    p.scatter_rays = cl::Kernel(sort_program_, p.gather ? "scatter_gather_rays" : "scatter_rays");
    if (p.gather) {
      p.sorted_origin = cl::Buffer(device_.context, CL_MEM_READ_WRITE, n * sizeof(cl_float4));
      p.sorted_direction = cl::Buffer(device_.context, CL_MEM_READ_WRITE, n * sizeof(cl_float4));
      SortScatterGatherRaysArgs{.queue = p.queue,
                                .count = count,
                                .keys = p.keys,
                                .buckets = p.buckets,
                                .sorted_queue = p.sorted_queue,
                                .ray_origin = p.origin,
                                .ray_direction = p.direction,
                                .sorted_origin = p.sorted_origin,
                                .sorted_direction = p.sorted_direction}
          .set(p.scatter_rays);
    } else {
      SortScatterRaysArgs{.queue = p.queue,
                          .count = count,
                          .keys = p.keys,
                          .buckets = p.buckets,
                          .sorted_queue = p.sorted_queue}
          .set(p.scatter_rays);
    }
  }
  if (set.any_hit) {
    // Unoccluded rays add their contribution (1) to the output, which starts at 0.
    std::vector<cl_float4> ones(n, cl_float4{{1, 1, 1, 0}});
    p.contribution = upload(ones.data(), n * sizeof(cl_float4));
  }
  bind_traversal(p);
  p.global = (n + local_size_ - 1) / local_size_ * local_size_;
  // Warm-up: PoCL compiles the work-group function on the first launch of a size.
  time(p);
  return p;
}

double KernelTracer::time(Prepared& p) const {
  const cl::CommandQueue& q = device_.queue;
  if (p.set->any_hit) q.enqueueFillBuffer(p.out, cl_float(0), 0, p.set->size() * sizeof(cl_float4));
  auto seconds = [](const cl::Event& e) {
    return static_cast<double>(e.getProfilingInfo<CL_PROFILING_COMMAND_END>() -
                               e.getProfilingInfo<CL_PROFILING_COMMAND_START>()) *
           1e-9;
  };
  std::vector<cl::Event> sort(4);
  if (p.reorder) {
    q.enqueueFillBuffer(p.buckets, cl_uint(0), 0, (8 << 12) * sizeof(cl_uint), nullptr, &sort[0]);
    q.enqueueNDRangeKernel(p.ray_keys, cl::NullRange, cl::NDRange(p.global),
                           cl::NDRange(local_size_), nullptr, &sort[1]);
    q.enqueueNDRangeKernel(p.scan_buckets, cl::NullRange, cl::NDRange(local_size_),
                           cl::NDRange(local_size_), nullptr, &sort[2]);
    q.enqueueNDRangeKernel(p.scatter_rays, cl::NullRange, cl::NDRange(p.global),
                           cl::NDRange(local_size_), nullptr, &sort[3]);
  }
  cl::Event e;
  q.enqueueNDRangeKernel(p.kernel, cl::NullRange, cl::NDRange(p.global), cl::NDRange(local_size_),
                         nullptr, &e);
  e.wait();
  p.last_sort_s = 0.0;
  if (p.reorder) {
    for (const cl::Event& s : sort) p.last_sort_s += seconds(s);
  }
  return seconds(e) + p.last_sort_s;
}

TraceResult KernelTracer::trace(Prepared& p) const {
  time(p);
  const size_t n = p.set->size();
  std::vector<cl_float4> out(n);
  device_.queue.enqueueReadBuffer(p.out, CL_TRUE, 0, n * sizeof(cl_float4), out.data());
  TraceResult r;
  if (p.set->any_hit) {
    r.occluded.resize(n);
    for (size_t i = 0; i < n; ++i) r.occluded[i] = out[i].s[0] == 0.0f;
  } else {
    r.prim.resize(n);
    r.t.resize(n);
    for (size_t i = 0; i < n; ++i) {
      int prim;
      std::memcpy(&prim, &out[i].s[3], sizeof prim);
      r.prim[i] = prim;
      r.t[i] = out[i].s[0];
    }
  }
  return r;
}

}  // namespace swell::test
