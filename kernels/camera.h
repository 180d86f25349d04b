// Pinhole camera.
#ifndef SWELL_CAMERA_H
#define SWELL_CAMERA_H

#include "shading.h"
#include "shared/device_types.h"

// Primary ray through `pixel` at the jitter (jx, jy) in [0, 1)^2 inside it (a box filter of width
// one pixel, as in the Cycles reference), through the pinhole. The direction is normalised, so hit
// distances are lengths.
SWELL_INLINE void camera_ray_at(__constant const FrameConstants* fc, uint pixel, float jx, float jy,
                                float3* origin, float3* direction) {
  uint x = pixel % (uint)fc->width;
  uint y = pixel / (uint)fc->width;
  float sx = ((float)x + jx) / (float)fc->width;
  float sy = ((float)y + jy) / (float)fc->height;
  float3 d = load_float3_constant(fc->camera_top_left) +
             sx * load_float3_constant(fc->camera_horizontal) -
             sy * load_float3_constant(fc->camera_vertical);
  *origin = load_float3_constant(fc->camera_origin);
  *direction = normalize(d);
}

// Primary ray of sample `sample` of `pixel`: its jitter is the sampler's camera pair (sampler.h).
SWELL_INLINE void camera_ray(__constant const FrameConstants* fc, uint pixel, uint sample,
                             float3* origin, float3* direction) {
  float jx, jy;
  sampler_uniform2(fc, sampler_pixel_id(fc, pixel), sample, -1, SWELL_RNG_CAMERA_X, &jx, &jy);
  camera_ray_at(fc, pixel, jx, jy, origin, direction);
}

#endif  // SWELL_CAMERA_H
