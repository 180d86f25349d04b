// Pinhole camera.
#ifndef SWELL_CAMERA_H
#define SWELL_CAMERA_H

#include "shading.h"
#include "shared/device_types.h"

// Primary ray of one pixel sample: a uniformly jittered position inside the pixel (a box filter of
// width one pixel, as in the Cycles reference), through the pinhole, for sample `sample` of
// `pixel` (the camera pair of the sampler, sampler.h). The direction is normalised, so hit
// distances are lengths.
SWELL_INLINE void camera_ray(__constant const FrameConstants* fc, uint pixel, uint sample,
                             float3* origin, float3* direction) {
  uint x = pixel % (uint)fc->width;
  uint y = pixel / (uint)fc->width;
  uint id = sampler_pixel_id(fc, pixel);
  float jx, jy;
  sampler_uniform2(fc, id, sample, -1, SWELL_RNG_CAMERA_X, &jx, &jy);
  float sx = ((float)x + jx) / (float)fc->width;
  float sy = ((float)y + jy) / (float)fc->height;
  float3 d = load_float3_constant(fc->camera_top_left) +
             sx * load_float3_constant(fc->camera_horizontal) -
             sy * load_float3_constant(fc->camera_vertical);
  *origin = load_float3_constant(fc->camera_origin);
  *direction = normalize(d);
}

#endif  // SWELL_CAMERA_H
