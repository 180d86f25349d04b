#include "render/render_stats.h"

#include <algorithm>
#include <cstdio>
#include <sstream>

namespace swell {

KernelStats& RenderStats::kernel(const std::string& name) {
  for (KernelStats& k : kernels) {
    if (k.name == name) return k;
  }
  kernels.push_back(KernelStats{name});
  return kernels.back();
}

double RenderStats::kernel_ms() const {
  double ms = 0.0;
  for (const KernelStats& k : kernels) ms += k.ms;
  return ms;
}

std::string format_stats_table(const RenderStats& s) {
  std::ostringstream out;
  char line[256];
  std::snprintf(line, sizeof line, "%-16s %9s %11s %14s %11s %7s\n", "kernel", "launches",
                "total ms", "items", "M items/s", "share");
  out << line;
  double total_ms = s.kernel_ms();
  for (const KernelStats& k : s.kernels) {
    std::snprintf(line, sizeof line, "%-16s %9llu %11.1f %14llu %11.2f %6.1f%%\n", k.name.c_str(),
                  static_cast<unsigned long long>(k.launches), k.ms,
                  static_cast<unsigned long long>(k.items), k.items_per_s() * 1e-6,
                  total_ms > 0.0 ? 100.0 * k.ms / total_ms : 0.0);
    out << line;
  }
  std::snprintf(line, sizeof line, "%-16s %9s %11.1f\n", "all kernels", "", total_ms);
  out << line;
  std::snprintf(line, sizeof line,
                "%s, %s, %dx%d, %d spp, %zu paths in flight, work-group %zu\n"
                "%.2f s: %.3f M paths/s, %.3f M rays/s (%llu rays",
                s.device.c_str(), s.integrator.c_str(), s.width, s.height, s.spp, s.paths,
                s.local_size, s.wall_s, s.paths_per_s() * 1e-6, s.rays_per_s() * 1e-6,
                static_cast<unsigned long long>(s.total_rays));
  out << line;
  if (s.closest_rays + s.shadow_rays > 0) {
    out << ": " << s.closest_rays << " closest + " << s.shadow_rays << " shadow";
    if (s.finish_rays > 0) out << " + " << s.finish_rays << " in finish_paths";
  }
  out << ")\n";
  if (!s.platform.empty()) {
    out << "OpenCL: " << s.platform << ", " << s.opencl_c << "; kernels built with "
        << s.build_options << "\n";
  }
  if (s.nonfinite_samples > 0) {
    out << "dropped " << s.nonfinite_samples << " NaN or infinite samples\n";
  }
  return out.str();
}

nlohmann::json stats_to_json(const RenderStats& s) {
  nlohmann::json kernels = nlohmann::json::object();
  for (const KernelStats& k : s.kernels) {
    kernels[k.name] = {{"launches", k.launches},
                       {"ms", k.ms},
                       {"items", k.items},
                       {"items_per_s", k.items_per_s()}};
  }
  return {{"device", s.device},
          {"platform", s.platform},
          {"opencl_c", s.opencl_c},
          {"build_options", s.build_options},
          {"integrator", s.integrator},
          {"width", s.width},
          {"height", s.height},
          {"spp", s.spp},
          {"paths", s.paths},
          {"samples_per_slot", s.samples_per_slot},
          {"local_size", s.local_size},
          {"setup_s", s.setup_s},
          {"wall_s", s.wall_s},
          {"samples", s.samples},
          {"paths_per_s", s.paths_per_s()},
          {"rays_per_s", s.rays_per_s()},
          {"rays", s.total_rays},
          {"closest_rays", s.closest_rays},
          {"finish_rays", s.finish_rays},
          {"shadow_rays", s.shadow_rays},
          {"nonfinite_samples", s.nonfinite_samples},
          {"bytes_per_path", s.bytes_per_path},
          {"device_bytes", s.device_bytes},
          {"kernels", kernels}};
}

void add_work(RenderStats& total, const RenderStats& part) {
  total.samples += part.samples;
  total.total_rays += part.total_rays;
  total.closest_rays += part.closest_rays;
  total.shadow_rays += part.shadow_rays;
  total.finish_rays += part.finish_rays;
  total.nonfinite_samples += part.nonfinite_samples;
  for (const KernelStats& k : part.kernels) {
    KernelStats& row = total.kernel(k.name);
    row.launches += k.launches;
    row.items += k.items;
    row.ms += k.ms;
  }
}

RenderStats sum_device_stats(const std::vector<DeviceShare>& devices) {
  RenderStats total;
  for (const DeviceShare& d : devices) {
    const RenderStats& s = d.stats;
    if (total.device.empty()) {
      total = s;
      total.kernels.clear();
      total.samples = total.total_rays = total.closest_rays = total.shadow_rays = 0;
      total.finish_rays = total.nonfinite_samples = 0;
      total.paths = total.device_bytes = 0;
      total.setup_s = 0.0;
    } else {
      total.device += " + " + s.device;
      // Unlike implementations (`--device pocl,intel`): each one's own, in device order.
      const auto join = [](std::string& into, const std::string& one) {
        if (into.find(one) == std::string::npos) into += " + " + one;
      };
      join(total.platform, s.platform);
      join(total.opencl_c, s.opencl_c);
      join(total.build_options, s.build_options);
    }
    total.paths += s.paths;
    total.device_bytes += s.device_bytes;
    total.setup_s = std::max(total.setup_s, s.setup_s);  // the devices set up side by side
    add_work(total, s);
  }
  total.wall_s = 0.0;
  return total;
}

namespace {

double share_of(const DeviceShare& d, const RenderStats& total) {
  return total.samples > 0 ? static_cast<double>(d.stats.samples) / total.samples : 0.0;
}

}  // namespace

std::string format_split_stats_table(const RenderStats& total,
                                     const std::vector<DeviceShare>& devices) {
  std::ostringstream out;
  for (const DeviceShare& d : devices) {
    char line[512];
    std::snprintf(line, sizeof line,
                  "device %d (%s): %llu chunks, %llu samples, %.1f%% of the samples%s\n", d.index,
                  d.device.c_str(), static_cast<unsigned long long>(d.chunks),
                  static_cast<unsigned long long>(d.stats.samples), 100.0 * share_of(d, total),
                  d.error.empty() ? "" : " (failed)");
    out << line << format_stats_table(d.stats) << "\n";
  }
  out << "all " << devices.size() << " devices:\n" << format_stats_table(total);
  return out.str();
}

nlohmann::json split_stats_to_json(const RenderStats& total,
                                   const std::vector<DeviceShare>& devices) {
  nlohmann::json j = stats_to_json(total);
  nlohmann::json rows = nlohmann::json::array();
  for (const DeviceShare& d : devices) {
    nlohmann::json row = {{"index", d.index},
                          {"device", d.device},
                          {"chunks", d.chunks},
                          {"samples", d.stats.samples},
                          {"share", share_of(d, total)},
                          {"stats", stats_to_json(d.stats)}};
    if (!d.error.empty()) row["error"] = d.error;
    rows.push_back(row);
  }
  j["devices"] = rows;
  return j;
}

}  // namespace swell
