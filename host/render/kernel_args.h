// The host side of the kernel interface table (kernels/shared/kernel_args.h): for each argument
// list, a struct with one field per entry, by name, that sets the kernel's arguments in the
// list's order; and the list itself as data, for the test that checks it against the compiled
// kernels (tests/kernel_args_test.cpp).
//
// The fields are references, so the struct is built where it is bound, with designated
// initializers in the list's order: a field left out, an unknown name or two out of order do not
// compile.
//   stage.bind({.nodes = sc.nodes, .blocks = sc.blocks, .queue = q, .count = n, ...});
#pragma once

#include <vector>

#include "cl/opencl.h"
#include "kernels/shared/device_types.h"
#include "kernels/shared/kernel_args.h"
#include "kernels/shared/path_state.h"
#include "render/device_scene.h"

namespace swell {

// One buffer per kind's queue (the kind_queues role), SWELL_KIND_* order.
using KindQueues = cl::Buffer[SWELL_NUM_KINDS];

// How a kernel takes an argument: the OpenCL address space of the roles.
enum class ArgSpace { constant, global, local, value };

// One argument of a kernel as the table lists it.
struct KernelArg {
  const char* name;
  ArgSpace space;
};

// The host's type of a value argument's OpenCL C type, and of a buffer's element.
#define SWELL_HOST_VALUE_uint cl_uint
#define SWELL_HOST_VALUE_int cl_int
#define SWELL_HOST_VALUE_ulong cl_ulong
#define SWELL_HOST_VALUE_float cl_float
#define SWELL_HOST_VALUE_float4 cl_float4
#define SWELL_HOST_VALUE_uint2 cl_uint2

// A field per entry, by role.
#define SWELL_HOST_FIELD_(role, type, name) const SWELL_HOST_TYPE_##role(type) & name;
#define SWELL_HOST_TYPE_constant(type) cl::Buffer
#define SWELL_HOST_TYPE_in(type) cl::Buffer
#define SWELL_HOST_TYPE_out(type) cl::Buffer
#define SWELL_HOST_TYPE_value(type) SWELL_HOST_VALUE_##type
#define SWELL_HOST_TYPE_local(type) cl::LocalSpaceArg
#define SWELL_HOST_TYPE_scene(type) DeviceScene
#define SWELL_HOST_TYPE_kind_queues(type) KindQueues

// Setting the arguments of an entry, from argument `i` on.
#define SWELL_HOST_SET_(role, type, name) SWELL_HOST_SET_##role(name)
#define SWELL_HOST_SET_constant(name) k.setArg(i++, name);
#define SWELL_HOST_SET_in(name) k.setArg(i++, name);
#define SWELL_HOST_SET_out(name) k.setArg(i++, name);
#define SWELL_HOST_SET_value(name) k.setArg(i++, name);
#define SWELL_HOST_SET_local(name) k.setArg(i++, name);
#define SWELL_HOST_SET_scene(name) SWELL_SCENE_BUFFERS(SWELL_HOST_SET_SCENE_)
#define SWELL_HOST_SET_SCENE_(type, buffer) k.setArg(i++, scene.buffer);
#define SWELL_HOST_SET_kind_queues(name) \
  for (const cl::Buffer& q : name) k.setArg(i++, q);

// The rows of an entry, as the compiled kernel names its arguments.
#define SWELL_HOST_ROW_(role, type, name) SWELL_HOST_ROW_##role(name)
#define SWELL_HOST_ROW_constant(name) {#name, ArgSpace::constant},
#define SWELL_HOST_ROW_in(name) {#name, ArgSpace::global},
#define SWELL_HOST_ROW_out(name) {#name, ArgSpace::global},
#define SWELL_HOST_ROW_value(name) {#name, ArgSpace::value},
#define SWELL_HOST_ROW_local(name) {#name, ArgSpace::local},
#define SWELL_HOST_ROW_scene(name) SWELL_SCENE_BUFFERS(SWELL_HOST_ROW_SCENE_)
#define SWELL_HOST_ROW_SCENE_(type, buffer) {#buffer, ArgSpace::global},
#define SWELL_HOST_ROW_kind_queues(name) SWELL_ALL_KINDS(SWELL_HOST_ROW_QUEUE_, ~)
#define SWELL_HOST_ROW_QUEUE_(A, NAME, name, vertex) {#name "_queue", ArgSpace::global},

// The struct `Struct` of the argument list LIST (a macro of X entries). A scene entry must be
// named `scene`.
#define SWELL_HOST_ARGS(Struct, LIST)                                         \
  struct Struct {                                                             \
    LIST(SWELL_HOST_FIELD_)                                                   \
    void set(cl::Kernel& k) const {                                           \
      cl_uint i = 0;                                                          \
      LIST(SWELL_HOST_SET_)                                                   \
    }                                                                         \
    static std::vector<KernelArg> table() { return {LIST(SWELL_HOST_ROW_)}; } \
  };

// RaygenArgs, IntersectArgs, ShadeArgs, ...: one per signature of swell.cl.
#define SWELL_HOST_SIGNATURE_(Signature) SWELL_HOST_ARGS(Signature##Args, SWELL_ARGS_##Signature)
SWELL_SIGNATURES(SWELL_HOST_SIGNATURE_)
#undef SWELL_HOST_SIGNATURE_

// A kernel of a program with the arguments of `Args`, bound all at once by name.
template <typename Args>
void bind(cl::Kernel& kernel, const Args& args) {
  args.set(kernel);
}

}  // namespace swell
