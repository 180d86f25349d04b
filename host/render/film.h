// The film: per-pixel sums of sample radiance and sample counts.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace swell {

// Bytes a film takes per pixel: four floats and a sample count, on the host and on the device.
inline constexpr uint64_t kFilmBytesPerPixel = 4 * sizeof(float) + sizeof(uint32_t);

// Bytes per pixel the host holds for a render on `devices` devices besides the devices' own
// memory: its films (and a copy when policies, a checkpoint or snapshots, read the film during the
// render), the image of the outputs, and the checkpoint when one is written. On a CPU device,
// whose memory is the host's, the device's budget counts them too (render/session.cpp).
uint64_t host_bytes_per_pixel(size_t devices, bool policies_read_film, bool checkpoint);

struct Film {
  int width = 0;
  int height = 0;
  // Four floats per pixel: the sum of the samples' RGB radiance, and (w) the number of rays the
  // pixel's paths traced.
  std::vector<float> sum;
  std::vector<uint32_t> count;  // samples added per pixel

  Film() = default;
  // Throws swell::Error naming the image size when the host has not the memory for it.
  Film(int w, int h);
  size_t pixels() const { return static_cast<size_t>(width) * static_cast<size_t>(height); }
  // The estimate of each pixel, sum / count, three floats per pixel (0 where count is 0).
  std::vector<float> mean_rgb() const;
  uint64_t total_samples() const;
  double total_rays() const;
};

// The film of the first `samples_done` samples in sample order: exactly what a checkpoint holds.
// `sums` are the double sums (RGB and rays per pixel) that a host-side sum of chunk films keeps,
// so that a resumed render sums exactly as one run straight through; empty where the film was
// summed on the device (one device).
struct FilmPrefix {
  uint64_t samples_done = 0;
  Film film;
  std::vector<double> sums;
};

}  // namespace swell
