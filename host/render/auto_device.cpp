#include "render/auto_device.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "bvh/bvh_builder.h"
#include "cl/kernel_sources.h"
#include "cl/program.h"
#include "core/error.h"
#include "core/hash.h"
#include "render/renderer.h"

namespace swell {
namespace {

// The calibration scene, built in so that `auto` needs no file: a closed box of diffuse walls
// (albedo 0.7, normals inwards) lit by a small quad under its ceiling, seen from inside. Every
// path bounces several times, so intersect, shade_diffuse and shadow, the kernels that take most
// of a render's time, weigh in it as they do in the Cornell box.
Scene calibration_scene() {
  Scene scene;
  scene.materials.push_back(SceneMaterial{"walls", glm::vec3(0.7f), glm::vec3(0.0f)});
  scene.materials.push_back(SceneMaterial{"light", glm::vec3(0.0f), glm::vec3(12.0f)});
  append_inward_box(scene, 0);
  // Facing down (-y): (b - a) x (c - a) = (0, -0.36, 0).
  const glm::vec3 a(-0.3f, 0.99f, -0.3f), b(0.3f, 0.99f, -0.3f), c(0.3f, 0.99f, 0.3f),
      d(-0.3f, 0.99f, 0.3f);
  scene.triangles.push_back(Triangle{{a, b, c}, 1});
  scene.triangles.push_back(Triangle{{a, c, d}, 1});
  return scene;
}

// 128 x 128 at 16 spp (262144 paths, one wavefront): about 0.3 s a render on 2 cores.
RenderSettings calibration_settings() {
  RenderSettings s;
  s.width = s.height = 128;
  s.spp = 16;
  s.max_bounces = 8;
  return s;
}

// Everything the choice depends on: each candidate's implementation, version, device and driver,
// the kernels and their options, and the calibration itself (its version below). Any change
// recalibrates.
std::string cache_key(const std::vector<DeviceInfo>& candidates) {
  uint64_t h = kFnv1aOffset;
  const auto add = [&h](const std::string& part) {
    const unsigned char separator = 0xff;
    h = fnv1a(part.data(), part.size(), h);
    h = fnv1a(&separator, 1, h);
  };
  add("calibration 1: box 128x128, 16 spp, 8 bounces, best of 2 interleaved rounds");
  for (const DeviceInfo& d : candidates) {
    for (const std::string* part :
         {&d.platform_name, &d.platform_version, &d.name, &d.driver_version, &d.opencl_c_version}) {
      add(*part);
    }
  }
  add(expand_includes(embedded_kernel_files(), "swell.cl"));
  add(default_build_options());
  return hex64(h);
}

const DeviceInfo* find(const std::vector<DeviceInfo>& candidates, const std::string& platform,
                       const std::string& name) {
  for (const DeviceInfo& d : candidates) {
    if (d.platform_name == platform && d.name == name) return &d;
  }
  return nullptr;
}

}  // namespace

std::filesystem::path auto_device_cache_file() {
  std::filesystem::path dir = user_cache_dir();
  return dir.empty() ? dir : dir / "auto-device.json";
}

AutoChoice choose_auto_device(const std::filesystem::path& cache_file) {
  std::vector<DeviceInfo> candidates;
  for (const DeviceInfo& d : list_devices()) {
    if (!d.is_cpu) continue;
    const bool seen = std::any_of(candidates.begin(), candidates.end(), [&](const DeviceInfo& c) {
      return c.platform_name == d.platform_name;
    });
    if (!seen) candidates.push_back(d);
  }
  if (candidates.empty()) {
    throw Error(
        "--device auto: no CPU device (auto picks among CPU implementations); the "
        "devices are:\n" +
        format_device_table(list_devices()));
  }
  if (candidates.size() == 1) {
    return {candidates.front(), "the only CPU implementation"};
  }
  const std::string key = cache_key(candidates);
  if (!cache_file.empty()) {
    try {
      std::ifstream in(cache_file);
      if (in) {
        const nlohmann::json j = nlohmann::json::parse(in);
        if (j.at("key") == key) {
          if (const DeviceInfo* d = find(candidates, j.at("platform"), j.at("device"))) {
            return {*d, "calibrated before, cached in " + cache_file.string()};
          }
        }
      }
    } catch (const std::exception&) {
      // A damaged or foreign cache file is measured again and replaced.
    }
  }

  const Scene scene = calibration_scene();
  const Bvh bvh = build_bvh(scene.triangles);
  const RenderSettings settings = calibration_settings();
  Camera camera;
  camera.position = glm::vec3(0.0f, 0.0f, 0.9f);
  camera.look_at = glm::vec3(0.0f, 0.0f, -1.0f);
  camera.fov_degrees = 60.0f;
  std::vector<std::unique_ptr<DeviceContext>> contexts;
  std::vector<std::unique_ptr<Renderer>> renderers;
  for (const DeviceInfo& d : candidates) {
    contexts.push_back(std::make_unique<DeviceContext>(d));
    renderers.push_back(std::make_unique<Renderer>(*contexts.back(), scene, bvh));
  }
  // Two rounds, the order reversed in the second, each implementation's best: a slow spell of a
  // shared machine then costs one round of one implementation, not the choice.
  std::vector<double> best(candidates.size(), 0.0);
  for (int round = 0; round < 2; ++round) {
    for (size_t n = 0; n < candidates.size(); ++n) {
      const size_t i = round == 0 ? n : candidates.size() - 1 - n;
      best[i] = std::max(best[i], renderers[i]->render(settings, camera).stats.paths_per_s());
    }
  }
  const size_t fastest =
      static_cast<size_t>(std::max_element(best.begin(), best.end()) - best.begin());
  const DeviceInfo& chosen = candidates[fastest];
  nlohmann::json measured = nlohmann::json::object();
  std::string how = "calibrated now:";
  for (size_t i = 0; i < candidates.size(); ++i) {
    measured[candidates[i].platform_name] = best[i];
    char figure[64];
    std::snprintf(figure, sizeof figure, " %.3f M paths/s", best[i] * 1e-6);
    how += std::string(i ? ";" : "") + " " + candidates[i].platform_name + figure;
  }
  if (!cache_file.empty()) {
    // Written whole or not at all (renamed into place); a cache that cannot be written only
    // costs the next `auto` a calibration.
    std::error_code ec;
    std::filesystem::create_directories(cache_file.parent_path(), ec);
    std::filesystem::path tmp = cache_file;
    tmp += ".tmp-" + std::to_string(::getpid());
    {
      std::ofstream out(tmp);
      out << nlohmann::json{{"key", key},
                            {"platform", chosen.platform_name},
                            {"device", chosen.name},
                            {"paths_per_s", measured}}
                 .dump(2)
          << "\n";
    }
    std::filesystem::rename(tmp, cache_file, ec);
    if (ec) {
      std::filesystem::remove(tmp, ec);
    } else {
      how += "; cached in " + cache_file.string();
    }
  }
  return {chosen, how};
}

}  // namespace swell
