// The film: per-pixel sums of sample radiance and sample counts.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "render/settings_table.h"

namespace swell {

// Bytes a film takes per pixel: four floats and a sample count, on the host and on the device.
inline constexpr uint64_t kFilmBytesPerPixel = 4 * sizeof(float) + sizeof(uint32_t);
// The AOV sums of a film with AOVs (--aov), per pixel, in the layout of kernels/aov.cl: albedo
// RGB, depth, normal XYZ, the samples whose camera ray hit something.
inline constexpr size_t kAovFloatsPerPixel = 8;
inline constexpr uint64_t kAovBytesPerPixel = kAovFloatsPerPixel * sizeof(float);

// The AOVs of a render (the host API of --aov; docs/aovs.md): each image is height rows of width
// pixels of `channels` floats, row 0 the image's top row (as numpy's H x W x C), each pixel the
// mean over its samples. An image of an AOV the render was not asked for is empty.
struct AovImages {
  int width = 0;
  int height = 0;
  // Reflectance of the first non-delta surface, RGB in [0, 1].
  std::vector<float> albedo;
  // World-space shading normal there, XYZ: the mean of unit vectors, not renormalised (shorter
  // than 1 where the pixel's samples saw different normals); 0 where no sample saw a surface.
  std::vector<float> normal;
  // Distance along the camera ray to the first hit, one float: the mean over the samples whose
  // camera ray hit something; +infinity where none did; 0 in a pixel without samples.
  std::vector<float> depth;
};

// Bytes per pixel the host holds for a render on `devices` devices besides the devices' own
// memory: its films (and a copy when policies, a checkpoint or snapshots, read the film during the
// render), the image of the outputs, and the checkpoint when one is written. On a CPU device,
// whose memory is the host's, the device's budget counts them too (render/session.cpp).
// With `aovs`, the films' AOV sums and the AOV images too.
uint64_t host_bytes_per_pixel(size_t devices, bool policies_read_film, bool checkpoint,
                              bool aovs = false);

struct Film {
  int width = 0;
  int height = 0;
  // Four floats per pixel: the sum of the samples' RGB radiance, and (w) the number of rays the
  // pixel's paths traced.
  std::vector<float> sum;
  std::vector<uint32_t> count;  // samples added per pixel
  // With AOVs: kAovFloatsPerPixel sums per pixel (kernels/aov.cl), summed like `sum`; else empty.
  std::vector<float> aov;

  Film() = default;
  // Throws swell::Error naming the image size when the host has not the memory for it.
  Film(int w, int h, bool aovs = false);
  bool has_aovs() const { return !aov.empty(); }
  size_t pixels() const { return static_cast<size_t>(width) * static_cast<size_t>(height); }
  // The estimate of each pixel, sum / count, three floats per pixel (0 where count is 0).
  std::vector<float> mean_rgb() const;
  // The means of the AOV sums (AovImages): the images of the AOVs in `which`; throws
  // swell::Error when the film has no AOVs.
  AovImages aov_images(AovSet which) const;
  uint64_t total_samples() const;
  double total_rays() const;
};

// The film of the first `samples_done` samples in sample order: exactly what a checkpoint holds.
// `sums` are the double sums (RGB and rays per pixel, then the AOV sums of a film with AOVs,
// kAovFloatsPerPixel per pixel) that a host-side sum of chunk films keeps,
// so that a resumed render sums exactly as one run straight through; empty where the film was
// summed on the device (one device).
struct FilmPrefix {
  uint64_t samples_done = 0;
  Film film;
  std::vector<double> sums;
};

}  // namespace swell
