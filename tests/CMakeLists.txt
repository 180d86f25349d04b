find_package(GTest REQUIRED)
find_package(Boost REQUIRED)
include(GoogleTest)

# Probe kernels that expose device functions (samplers, RNG) to the tests; they include files
# from kernels/, so both folders are embedded together for them.
file(GLOB SWELL_TEST_KERNEL_FILES CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
     ${CMAKE_CURRENT_SOURCE_DIR}/kernels/*.cl ${CMAKE_CURRENT_SOURCE_DIR}/kernels/*.h)
swell_embed(SWELL_EMBEDDED_TEST_KERNELS ${CMAKE_CURRENT_SOURCE_DIR} embedded_test_kernel_files
            "${SWELL_TEST_KERNEL_FILES}")

add_library(swell_test_support STATIC support/test_support.cpp support/image_stats.cpp
            support/chi_square.cpp support/ray_sets.cpp support/generated_scene.cpp
            ${SWELL_EMBEDDED_TEST_KERNELS})
target_link_libraries(swell_test_support PUBLIC swell_core GTest::gtest Boost::headers)
target_include_directories(swell_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# AddressSanitizer reserves terabytes of address space for its shadow memory, so the tests that
# bound a command's memory with `ulimit -v` bound it by their timeout alone there.
if(SWELL_SANITIZE)
  target_compile_definitions(swell_test_support PUBLIC SWELL_SANITIZE_BUILD=1)
endif()
# gtest's main with a TMPDIR of its own per test process (support/test_main.cpp), for ctest -j.
add_library(swell_test_main STATIC support/test_main.cpp)
target_link_libraries(swell_test_main PUBLIC GTest::gtest swell_core)
target_compile_definitions(swell_test_main PRIVATE
                           SWELL_TEST_INTEL_OPENCL_DIR="${SWELL_INTEL_OPENCL_DIR}")
# ../shared holds the public scenes and the reference render; tests that need it skip without it.
target_compile_definitions(swell_test_support PUBLIC
  SWELL_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared"
  SWELL_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  SWELL_BINARY="$<TARGET_FILE:swell>")

# One executable per concern. Every TEST becomes its own ctest entry.
function(swell_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE swell_test_support swell_test_main)
  add_dependencies(${name} swell)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

swell_test(bvh_test bvh_test.cpp)
swell_test(loader_test loader_test.cpp)
swell_test(texture_loader_test texture_loader_test.cpp)
swell_test(material_textures_test material_textures_test.cpp)
swell_test(gltf_loader_test gltf_loader_test.cpp)
swell_test(sampling_test sampling_test.cpp)
swell_test(sampler_test sampler_test.cpp)
swell_test(bsdf_test bsdf_test.cpp)
swell_test(environment_test environment_test.cpp)
swell_test(texture_sampling_test texture_sampling_test.cpp)
swell_test(punctual_light_test punctual_light_test.cpp)
swell_test(alpha_test alpha_test.cpp)
swell_test(normal_map_test normal_map_test.cpp)
swell_test(vertex_color_test vertex_color_test.cpp)
swell_test(render_test render_test.cpp)
swell_test(aov_test aov_test.cpp)
swell_test(cli_test cli_test.cpp)
swell_test(settings_test settings_test.cpp)
swell_test(chunks_test chunks_test.cpp)
# PoCL lists its `basic` device next to `pthread` only when asked to.
add_executable(device_test device_test.cpp)
target_link_libraries(device_test PRIVATE swell_test_support swell_test_main)
gtest_discover_tests(device_test DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 300 ENVIRONMENT "POCL_DEVICES=pthread basic")
# A render split across PoCL's pthread and basic devices.
add_executable(split_render_test split_render_test.cpp)
target_link_libraries(split_render_test PRIVATE swell_test_support swell_test_main)
add_dependencies(split_render_test swell)
gtest_discover_tests(split_render_test DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 300 ENVIRONMENT "POCL_DEVICES=pthread basic")
swell_test(compare_test compare_test.cpp)
swell_test(reference_test reference_test.cpp)
swell_test(bad_input_test bad_input_test.cpp)
swell_test(recovery_test recovery_test.cpp)
swell_test(kernel_sources_test kernel_sources_test.cpp)
# Every kernel's arguments against the kernel interface table (kernels/shared/kernel_args.h).
swell_test(kernel_args_test kernel_args_test.cpp)
swell_test(ray_sets_test ray_sets_test.cpp)
# mpirun -np 2 and 3 (tests skip when swell is built without MPI or mpirun is missing).
swell_test(mpi_test mpi_test.cpp)

# The device-independent tests again on Intel's CPU OpenCL runtime, where scripts/setup.sh installed
# it: the same executables, registered a second time as Intel.<Suite>.<Test> with label `intel`
# and SWELL_TEST_IMPLEMENTATION=intel, so that they see Intel's runtime alone
# (support/test_main.cpp). Everything above runs on PoCL alone. The subset keeps
# ./scripts/test.sh under 15 minutes on 2 cores (docs/testing.md): the kernels' tests, not the
# host's (loader, BVH build, settings, bad input), which do not depend on the implementation.
# `ctest -L intel` runs them; `ctest -LE intel` the rest.
function(swell_test_on_intel name)
  cmake_parse_arguments(ARG "" "FILTER" "" ${ARGN})
  set(filter)
  if(ARG_FILTER)
    set(filter TEST_FILTER ${ARG_FILTER})
  endif()
  # 900 s, not 300: a test that builds several kernel variants (lane widths, append variants)
  # compiles each on Intel's compiler, about 12 s of CPU each, which took over 300 s on a loaded
  # machine; swell caches the binaries (~/.cache/swell), so later runs load them at once.
  gtest_discover_tests(${name} TEST_PREFIX "Intel." ${filter} DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 900 LABELS intel
                                  ENVIRONMENT "SWELL_TEST_IMPLEMENTATION=intel")
endfunction()
if(SWELL_HAVE_INTEL_OPENCL)
  foreach(t render_test bsdf_test sampling_test sampler_test environment_test reference_test
            device_test)
    swell_test_on_intel(${t})
  endforeach()
  # Resume bit for bit and checkpoints of renders; the checkpoint file format is the host's.
  swell_test_on_intel(recovery_test FILTER "Resume.*:CheckpointResume.*:TimeLimit.*:NonFinite.*")
  # The traversal kernels against brute force, and every kernel's arguments as Intel reports them.
  swell_test_on_intel(bvh_test FILTER "BvhKernels.*")
  swell_test_on_intel(kernel_args_test)
  # Device lists named by whatever the implementation calls its device.
  swell_test_on_intel(bad_input_test FILTER "BadInput.Device*")
endif()
# PoCL and Intel side by side: the same seed on both, and renders split across the two.
add_executable(implementations_test implementations_test.cpp)
target_link_libraries(implementations_test PRIVATE swell_test_support swell_test_main)
add_dependencies(implementations_test swell)
gtest_discover_tests(implementations_test DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 900 LABELS intel
                                ENVIRONMENT "SWELL_TEST_IMPLEMENTATION=all")

# The kernels compiled offline for NVIDIA and AMD GPU targets with every OpenCL extension off
# (scripts/gpu_targets.sh), and a kernel that needs an extension, which that check must reject.
set(SWELL_GPU_TARGETS_ENV SWELL_BVH_WIDTH=${SWELL_BVH_WIDTH} SWELL_BLOCK_SIZE=${SWELL_BLOCK_SIZE})
add_test(NAME GpuTargets.KernelsCompileForNvidiaAndAmdWithoutExtensions
         COMMAND ${CMAKE_SOURCE_DIR}/scripts/gpu_targets.sh ${CMAKE_CURRENT_BINARY_DIR}/out/gpu_targets)
add_test(NAME GpuTargets.RejectsAKernelThatNeedsAnExtension
         COMMAND ${CMAKE_SOURCE_DIR}/scripts/gpu_targets.sh
                 ${CMAKE_CURRENT_BINARY_DIR}/out/gpu_targets_rejected)
set_tests_properties(GpuTargets.KernelsCompileForNvidiaAndAmdWithoutExtensions PROPERTIES
                     ENVIRONMENT "${SWELL_GPU_TARGETS_ENV}" TIMEOUT 300)
set_tests_properties(GpuTargets.RejectsAKernelThatNeedsAnExtension PROPERTIES
                     ENVIRONMENT "SWELL_KERNEL_DIR=${CMAKE_CURRENT_SOURCE_DIR}/kernels/uses_extension"
                     PASS_REGULAR_EXPRESSION "requires cl_khr_fp64 support" TIMEOUT 300)

# Microbenchmarks (not tests): run by scripts/bench.sh.
find_package(benchmark REQUIRED)
add_executable(kernel_bench benchmarks/kernel_bench.cpp)
target_link_libraries(kernel_bench PRIVATE swell_test_support benchmark::benchmark)
set_target_properties(kernel_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/benchmarks)

# The traversal benchmark against Embree 3 (issue 14, section 2): only where Embree is installed
# (Debian's libembree-dev); nothing else links it. Run by `scripts/bench.sh --matrix embree`.
find_package(embree 3 CONFIG QUIET)
if(embree_FOUND)
  add_executable(traversal_bench benchmarks/traversal_bench.cpp)
  target_link_libraries(traversal_bench PRIVATE swell_test_support embree)
  set_target_properties(traversal_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/benchmarks)
else()
  message(STATUS "Embree 3 not found: traversal_bench is not built (apt-get install libembree-dev)")
endif()

# The peers matrix's pure-Python parts (scripts/bench_peers.py), without the peers: detection,
# the interleaved rounds and ratios with fake renderers, relMSE against `swell compare`.
add_test(NAME PeersBench.PurePython COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/peers_bench_test.py -v)
set_tests_properties(PeersBench.PurePython PROPERTIES TIMEOUT 60
                     ENVIRONMENT "SWELL_BINARY=$<TARGET_FILE:swell>")

# The Python module's pytest suite (tests/python/), where the module is built (python/): one ctest
# entry per file. The denoiser's tests skip, saying why, without pyoidn (scripts/setup.sh).
if(SWELL_PYTHON_MODULE_DIR)
  foreach(suite module denoise)
    add_test(NAME Python.${suite}
             COMMAND ${SWELL_PYTHON_EXECUTABLE_FOUND} -m pytest -q -rs -p no:cacheprovider
                     ${CMAKE_CURRENT_SOURCE_DIR}/python/test_${suite}.py)
    set_tests_properties(Python.${suite} PROPERTIES TIMEOUT 600 ENVIRONMENT
      "PYTHONPATH=${SWELL_PYTHON_MODULE_DIR};SWELL_BINARY=$<TARGET_FILE:swell>;SWELL_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
  endforeach()
endif()
