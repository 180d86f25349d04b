// Device code shared by every kernel stage. Each header includes what it uses, so the order
// here does not matter.
#ifndef SWELL_COMMON_H
#define SWELL_COMMON_H
#include "bvh_packet.h"
#include "bvh_traverse.h"
#include "camera.h"
#include "shading.h"
#include "shared/device_types.h"
#endif  // SWELL_COMMON_H
