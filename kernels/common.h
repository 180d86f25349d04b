// Device code shared by every kernel, in dependency order.
#ifndef SWELL_COMMON_H
#define SWELL_COMMON_H
#include "shared/device_types.h"
#include "rng.h"
#include "geometry.h"
#include "sampling.h"
#include "camera.h"
#include "bvh_traverse.h"
#include "path_vertex.h"
#endif  // SWELL_COMMON_H
