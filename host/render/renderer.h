// The host side of rendering: builds the program for a device, uploads the scene, and runs the
// wavefront (or the megakernel) batch by batch into a film.
//
// One batch of the wavefront (Batch::wavefront in renderer.cpp):
//   raygen -> { intersect_sorted -> shade_diffuse, shade_glossy, shade_glass,
//               shade_escaped -> shadow -> swap queues } per bounce -> accumulate
// (a scene whose materials are all diffuse, without an environment, runs intersect, which does
// not sort, and only shade_diffuse; shade_escaped runs only with an environment).
// Batches run in global sample order until every pixel has its samples.
#pragma once

#include <functional>
#include <memory>
#include <optional>

#include "bvh/bvh_builder.h"
#include "cl/device.h"
#include "render/device_scene.h"
#include "render/film.h"
#include "render/render_policies.h"
#include "render/render_stats.h"
#include "render/settings.h"
#include "scene/scene.h"

namespace swell {

// The per-frame constants for these settings and camera.
FrameConstants make_frame_constants(const RenderSettings& settings, const Camera& camera,
                                    const SceneConstants& scene);

// One ray set the wavefront hands to `intersect` (closest hits, tmax infinite) or to `shadow`
// (any hit, the direction reaching the light point at tmax = 1), in the order of its queue.
// Rays traced inside finish_paths (the wavefront's tail) are not in any set.
struct TracedRays {
  enum class Kind { closest, shadow };
  Kind kind = Kind::closest;
  int bounce = 0;  // 0: camera rays and the shadow rays of their hits
  float tmax = 0.0f;
  std::vector<cl_float4> origin, direction;
};

// What the caller gives a render: the policies of its loop (progress, stop, time limit,
// snapshots, checkpoints: render_policies.h), the film to resume, the memory budget and a debug
// hook.
struct RenderControl : RenderPolicies {
  // Continue a render: the film of its first `resume_samples` samples (in sample order).
  const Film* resume_film = nullptr;
  uint64_t resume_samples = 0;
  // Device memory the render may use (0: 90% of the device's global memory). When the
  // wavefront does not fit, it is made smaller (with a warning in RenderResult::warnings).
  uint64_t device_memory_limit = 0;
  // Bytes the host holds for this render besides the devices' memory (host_bytes_per_pixel,
  // render/film.h; 0: the film read back only). A CPU device's memory is the host's, so its
  // budget counts them: a render that does not fit is refused before anything is allocated.
  uint64_t host_bytes = 0;
  // A debug hook for the traversal benchmark and its test (tests/support/ray_sets.h): when set,
  // the wavefront reads back each ray set right before tracing it and passes it here. It costs
  // a synchronisation and a copy per launch, so renders that are timed leave it unset; it changes
  // nothing else (the film is the same bit for bit).
  std::function<void(const TracedRays&)> on_traced_rays;
};

struct RenderResult {
  Film film;
  RenderStats stats;
  bool complete = false;  // false when stopped early (every pixel still has >= samples/pixel - 1)
  std::vector<std::string> warnings;  // e.g. a wavefront made smaller to fit the device
};

class Renderer {
 public:
  // Builds the OpenCL program for the device (with extra build options appended) and uploads the
  // scene and its BVH.
  Renderer(const DeviceContext& device, const Scene& scene, const Bvh& bvh,
           const std::string& extra_build_options = "");
  // The same with the scene on the device already, so that a caller can free the host's scene
  // before the program is built (open_devices): the compiler's memory then never adds to it.
  Renderer(const DeviceContext& device, DeviceScene scene,
           const std::string& extra_build_options = "");
  ~Renderer();

  // One render's device state: the frame constants, the wavefront sized for this device, the
  // film, and the kernels warmed up. A split render keeps one per device and renders chunk after
  // chunk with it, so nothing is allocated or compiled again between chunks.
  class Session {
   public:
    Session(Session&&) noexcept;
    Session& operator=(Session&&) noexcept;
    ~Session();

    // Adds global samples [first, first + count) to the device film, in batches of at most
    // batch_samples() in sample order. `stop_requested` is polled after every batch; false when it
    // stopped the range before its end (the device film then holds part of the range).
    bool accumulate_range(uint64_t first, uint64_t count,
                          const std::function<bool()>& stop_requested = {});
    // The film of global samples [first, first + count) alone: the device film is zeroed, the
    // range accumulated and the film read back; empty when stopped before the range was done.
    // The samples and rays add up in stats().
    std::optional<Film> render_range(uint64_t first, uint64_t count,
                                     const std::function<bool()>& stop_requested = {});
    Film read_film();
    void upload_film(const Film& film);  // a render resumed from a checkpoint

    // The kernel rows and counts of every range rendered so far (wall_s is the caller's).
    const RenderStats& stats() const;
    // The same with the counters the device keeps (NaN samples, finish_paths' rays) read back
    // now, a synchronisation: once, after the last range accumulated in place.
    const RenderStats& final_stats();
    // Warnings of the set-up, e.g. a wavefront made smaller to fit the device.
    const std::vector<std::string>& warnings() const;
    size_t paths() const;
    size_t batch_samples() const;  // samples per batch: paths, times samples_per_slot

    struct State;  // session.h

   private:
    friend class Renderer;
    explicit Session(std::unique_ptr<State> state);
    std::unique_ptr<State> state_;
  };

  // Sets up a render of these settings on this device. Of `control` it reads only
  // device_memory_limit and on_traced_rays (copied); the rest belongs to the caller's loop.
  Session begin(const RenderSettings& settings, const Camera& camera,
                const RenderControl& control = {});

  // A whole render on this device, in global sample order, with progress, stop, time limit,
  // snapshots, checkpoints and resume as `control` asks: the render loop (split_render.h) with
  // this device as its one worker, its chunks its batches, summed in its own film.
  RenderResult render(const RenderSettings& settings, const Camera& camera,
                      const RenderControl& control = {});

  const DeviceContext& device() const { return device_; }
  double setup_seconds() const { return setup_s_; }

  struct Impl;  // the program, its kernels and the scene on the device (renderer.cpp)

 private:
  const DeviceContext& device_;
  std::unique_ptr<Impl> impl_;
  double setup_s_ = 0.0;
};

}  // namespace swell
