// The kernel interface table (kernels/shared/kernel_args.h, tests/kernels/probe_args.h) against
// the compiled kernels: each program is built with -cl-kernel-arg-info, and every kernel the
// table lists must take exactly its arguments, by name, in order, in the address space of their
// role. The host binds by the same table (host/render/kernel_args.h), so this is what keeps a
// kernel's signature and its bind in step.
#include <gtest/gtest.h>

#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "cl/program.h"
#include "render/kernel_args.h"
#include "render/pipeline.h"
#include "support/probe.h"
#include "support/test_support.h"

namespace swell {
namespace {

cl_kernel_arg_address_qualifier qualifier_of(ArgSpace space) {
  switch (space) {
    case ArgSpace::constant:
      return CL_KERNEL_ARG_ADDRESS_CONSTANT;
    case ArgSpace::global:
      return CL_KERNEL_ARG_ADDRESS_GLOBAL;
    case ArgSpace::local:
      return CL_KERNEL_ARG_ADDRESS_LOCAL;
    case ArgSpace::value:
      break;
  }
  return CL_KERNEL_ARG_ADDRESS_PRIVATE;
}

// A program built with argument info. The kernel cache is off: a binary loaded from it need not
// keep the argument names.
cl::Program program_with_arg_info(const SourceFiles& files, const char* root,
                                  const std::string& options) {
  setenv("SWELL_KERNEL_CACHE", "0", 1);
  return build_program(test::default_device(), files, root, options + " -cl-kernel-arg-info");
}

// Every argument of `name` in `program` against `table`.
void expect_matches(const cl::Program& program, const char* name,
                    const std::vector<KernelArg>& table) {
  SCOPED_TRACE(name);
  cl::Kernel k(program, name);
  const cl_uint count = k.getInfo<CL_KERNEL_NUM_ARGS>();
  ASSERT_EQ(count, table.size()) << "arguments of " << name;
  for (cl_uint i = 0; i < count; ++i) {
    std::string arg = k.getArgInfo<CL_KERNEL_ARG_NAME>(i);
    // Some drivers count the terminating zero in the string's size.
    arg.erase(arg.find_last_not_of('\0') + 1);
    EXPECT_EQ(arg, table[i].name) << "argument " << i;
    EXPECT_EQ(k.getArgInfo<CL_KERNEL_ARG_ADDRESS_QUALIFIER>(i), qualifier_of(table[i].space))
        << "address space of argument " << i << ", " << table[i].name;
  }
}

// The renderer's kernels, at the CPU's and the GPU's shade lane widths.
TEST(KernelArgs, EveryKernelMatchesTheTable) {
  for (const char* lanes : {"-DSWELL_SHADE_LANES=8", "-DSWELL_SHADE_LANES=1"}) {
    SCOPED_TRACE(lanes);
    const DeviceContext& device = test::default_device();
    cl::Program program = program_with_arg_info(embedded_kernel_files(), "swell.cl",
                                                build_options_for(device.info, lanes, 8));
    size_t kernels = 0;
#define SWELL_CHECK_KERNEL_(name, Signature)                \
  expect_matches(program, #name, Signature##Args::table()); \
  ++kernels;
    SWELL_KERNELS(SWELL_CHECK_KERNEL_)
#undef SWELL_CHECK_KERNEL_
    // And the program has no kernel the table leaves out.
    std::vector<cl::Kernel> all;
    program.createKernels(&all);
    EXPECT_EQ(all.size(), kernels);
  }
}

// The probe kernels the tests bind by name (tests/kernels/probe_args.h).
TEST(KernelArgs, ProbeKernelsMatchTheirTable) {
  const SourceFiles files = test::kernel_and_probe_files();
  std::map<std::string, cl::Program> programs;  // one build per probe file
  auto program_of = [&](const char* file) -> const cl::Program& {
    auto it = programs.find(file);
    if (it == programs.end()) {
      it =
          programs.emplace(file, program_with_arg_info(files, file, default_build_options())).first;
    }
    return it->second;
  };
#define SWELL_CHECK_PROBE_(name, Signature, file) \
  expect_matches(program_of(file), #name, test::Signature##Args::table());
  SWELL_PROBE_KERNELS(SWELL_CHECK_PROBE_)
#undef SWELL_CHECK_PROBE_
  std::map<std::string, cl::Program> lane_programs;  // built as the 8-lane shade kernel is
  auto lane_program_of = [&](const char* file) -> const cl::Program& {
    auto it = lane_programs.find(file);
    if (it == lane_programs.end()) {
      it = lane_programs
               .emplace(file, program_with_arg_info(
                                  files, file, default_build_options() + " -DSWELL_SHADE_LANES=8"))
               .first;
    }
    return it->second;
  };
#define SWELL_CHECK_LANE_PROBE_(name, Signature, file) \
  expect_matches(lane_program_of(file), #name, test::Signature##Args::table());
  SWELL_PROBE_LANE_KERNELS(SWELL_CHECK_LANE_PROBE_)
#undef SWELL_CHECK_LANE_PROBE_
}

// The host's structs take the scene as one field and the kind queues as one array, and set one
// kernel argument for each of their buffers.
TEST(KernelArgs, SceneAndKindQueuesExpandToTheirBuffers) {
  std::vector<KernelArg> shade = ShadeArgs::table();
  ASSERT_GE(shade.size(), 10u);
  EXPECT_STREQ(shade[1].name, "triangles");
  EXPECT_STREQ(shade[4].name, "delta_lights");
  EXPECT_STREQ(shade[7].name, "textures");
  EXPECT_STREQ(shade[9].name, "texels8");
  EXPECT_STREQ(shade[11].name, "env_cdf");
  size_t queues = 0;
  for (const KernelArg& a : IntersectSortedArgs::table()) {
    queues += std::string(a.name).ends_with("_queue") ? 1 : 0;
  }
  EXPECT_EQ(queues, static_cast<size_t>(SWELL_NUM_KINDS));
}

}  // namespace
}  // namespace swell
