// The scene as the shading code sees it: the buffers of DeviceScene (host/render/device_scene.h),
// in one struct, and that struct made of the kernel arguments of a scene (the `scene` role of
// kernels/shared/kernel_args.h, which lists the buffers and says what they hold).
#ifndef SWELL_SCENE_VIEW_H
#define SWELL_SCENE_VIEW_H

#include "shared/device_types.h"
#include "shared/kernel_args.h"

#define SWELL_SCENE_FIELD_(type, name) __global const type* name;
typedef struct SceneView {
  SWELL_SCENE_BUFFERS(SWELL_SCENE_FIELD_)
} SceneView;
#undef SWELL_SCENE_FIELD_

// The SceneView of a kernel's scene arguments, in a kernel that takes them.
#define SWELL_SCENE_VIEW \
  { SWELL_DROP_FIRST(SWELL_SCENE_BUFFERS(SWELL_SCENE_PASS_)) }

#endif  // SWELL_SCENE_VIEW_H
