cmake_minimum_required(VERSION 3.25)
project(swell VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SWELL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SWELL_BUILD_TESTS "Build the test suite" ON)
option(SWELL_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
option(SWELL_MPI "Render across the ranks of an MPI job when Open MPI is found" ON)
set(SWELL_BVH_WIDTH 8 CACHE STRING "Children per BVH node: 4 or 8")
set(SWELL_BLOCK_SIZE 8 CACHE STRING "Triangles per leaf block: 4 or 8")

if(SWELL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# OpenCL 1.2 API through the Khronos C++ bindings; the kernels are OpenCL C 1.2.
set(OpenCL_CL_VERSION 120)
find_package(OpenCL REQUIRED)
find_package(OpenCLHeaders REQUIRED)
find_package(OpenCLHeadersCpp REQUIRED)
# OpenImageIO through pkg-config: Debian 12's CMake config of OIIO 2.4 names include folders of
# optional packages (OpenCV, PyImath) that are not installed with it, which fails configuration.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
find_package(tinyobjloader CONFIG REQUIRED)
# Debian's tinygltf 2.7 is a shared library (built with stb_image, which swell never calls: images
# go through OpenImageIO, scene/gltf_loader.cpp).
find_package(TinyGLTF CONFIG REQUIRED)
find_package(glm CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(Threads REQUIRED)

include(cmake/Embed.cmake)

# Kernel sources (and the shared header) become strings inside the binary.
file(GLOB_RECURSE SWELL_KERNEL_FILES CONFIGURE_DEPENDS RELATIVE ${CMAKE_SOURCE_DIR}/kernels
     ${CMAKE_SOURCE_DIR}/kernels/*.cl ${CMAKE_SOURCE_DIR}/kernels/*.h)
swell_embed(SWELL_EMBEDDED_KERNELS ${CMAKE_SOURCE_DIR}/kernels embedded_kernel_files
            "${SWELL_KERNEL_FILES}")

file(GLOB_RECURSE SWELL_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/host/*.cpp)
list(FILTER SWELL_CORE_SOURCES EXCLUDE REGEX ".*/host/main\\.cpp$")
# MPI (mpirun -np N swell render ...): host/mpi/mpi_*.cpp call the MPI library; without it,
# job_without_mpi.cpp makes a run under mpirun a clear error.
if(SWELL_MPI)
  # The C API from C++, without the deprecated C++ bindings.
  set(MPI_CXX_SKIP_MPICXX ON)
  find_package(MPI COMPONENTS CXX)
endif()
if(SWELL_MPI AND MPI_CXX_FOUND)
  set(SWELL_HAVE_MPI ON)
  list(FILTER SWELL_CORE_SOURCES EXCLUDE REGEX ".*/host/mpi/job_without_mpi\\.cpp$")
  message(STATUS "swell: MPI on")
else()
  set(SWELL_HAVE_MPI OFF)
  list(FILTER SWELL_CORE_SOURCES EXCLUDE REGEX ".*/host/mpi/mpi_[^/]*\\.cpp$")
  message(STATUS "swell: MPI off (Open MPI not found or SWELL_MPI=OFF)")
endif()

add_library(swell_core STATIC ${SWELL_CORE_SOURCES} ${SWELL_EMBEDDED_KERNELS})
# Position-independent, so that the Python module (python/) links it into a shared object.
set_target_properties(swell_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(swell_core PUBLIC ${CMAKE_SOURCE_DIR}/host ${CMAKE_SOURCE_DIR})
target_compile_definitions(swell_core PUBLIC CL_HPP_TARGET_OPENCL_VERSION=120
                           CL_HPP_MINIMUM_OPENCL_VERSION=120 CL_HPP_ENABLE_EXCEPTIONS
                           GLM_FORCE_XYZW_ONLY SWELL_BVH_WIDTH=${SWELL_BVH_WIDTH}
                           SWELL_BLOCK_SIZE=${SWELL_BLOCK_SIZE})
target_compile_options(swell_core PRIVATE -Wall -Wextra -Wno-missing-field-initializers)
# Open Image Denoise is loaded at run time (image/denoise.h), from the pyoidn that
# scripts/setup.sh installs into deps/python among other places.
set_source_files_properties(${CMAKE_SOURCE_DIR}/host/image/denoise.cpp PROPERTIES
                            COMPILE_DEFINITIONS SWELL_PYTHON_PACKAGES_DIR="${CMAKE_SOURCE_DIR}/deps/python")
target_link_libraries(swell_core PUBLIC ${CMAKE_DL_LIBS})
target_link_libraries(swell_core PUBLIC OpenCL::OpenCL OpenCL::HeadersCpp PkgConfig::OIIO
                      glm::glm nlohmann_json::nlohmann_json Threads::Threads CLI11::CLI11)
if(SWELL_HAVE_MPI)
  target_link_libraries(swell_core PUBLIC MPI::MPI_CXX)
  target_compile_definitions(swell_core PUBLIC SWELL_HAVE_MPI=1)
endif()
if(SWELL_BUILD_FUZZERS)
  # libFuzzer (clang): instrument swell's code, and tinyobjloader compiled from its header.
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SWELL_BUILD_FUZZERS needs clang: -DCMAKE_CXX_COMPILER=clang++")
  endif()
  target_compile_options(swell_core PUBLIC -fsanitize=fuzzer-no-link,address,undefined -g)
  target_link_options(swell_core PUBLIC -fsanitize=address,undefined)
  target_sources(swell_core PRIVATE tests/fuzz/tinyobj_implementation.cpp
                 tests/fuzz/tinygltf_implementation.cpp)
  # tinygltf without its stb_image reader and writer, in every file that includes it (the class's
  # default callbacks name them): swell gives it an image callback (scene/gltf_loader.cpp).
  target_compile_definitions(swell_core PUBLIC TINYGLTF_NO_STB_IMAGE TINYGLTF_NO_STB_IMAGE_WRITE)
  foreach(target fuzz_obj fuzz_scene_json fuzz_checkpoint fuzz_gltf)
    add_executable(${target} tests/fuzz/${target}.cpp)
    target_link_libraries(${target} PRIVATE swell_core)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  endforeach()
else()
  target_link_libraries(swell_core PUBLIC tinyobjloader::tinyobjloader TinyGLTF::TinyGLTF)
endif()

# Intel's CPU OpenCL runtime where scripts/setup.sh installed it (docs/devices-and-mpi.md, "Two
# OpenCL implementations"). ocl-icd is pointed at its vendors folder from inside swell
# (host/cl/device.cpp), and every executable loads the runtime's own TBB (2023) at start-up: Intel's
# runtime, opened later by the ICD loader, shares the process's one libtbb.so.12, and the one
# OpenImageIO brings (Debian's 2021.8) is too old for it (its platform then lists no device).
# oneTBB keeps libtbb.so.12 backward compatible, so OpenImageIO runs on the newer one. Not in the
# sanitizer build: see docs/testing.md.
set(SWELL_INTEL_OPENCL_DIR "${CMAKE_SOURCE_DIR}/deps/intel-opencl" CACHE PATH
    "Where scripts/setup.sh installs Intel's CPU OpenCL runtime")
if(EXISTS "${SWELL_INTEL_OPENCL_DIR}/lib/libtbb.so.12" AND EXISTS "${SWELL_INTEL_OPENCL_DIR}/vendors"
   AND NOT SWELL_SANITIZE)
  set(SWELL_HAVE_INTEL_OPENCL ON)
  target_compile_definitions(swell_core PRIVATE
                             SWELL_INTEL_OPENCL_VENDORS="${SWELL_INTEL_OPENCL_DIR}/vendors")
  target_link_options(swell_core PUBLIC "LINKER:--no-as-needed"
                      "${SWELL_INTEL_OPENCL_DIR}/lib/libtbb.so.12" "LINKER:--as-needed"
                      "LINKER:-rpath,${SWELL_INTEL_OPENCL_DIR}/lib")
  message(STATUS "swell: Intel's CPU OpenCL runtime in ${SWELL_INTEL_OPENCL_DIR}")
else()
  set(SWELL_HAVE_INTEL_OPENCL OFF)
  message(STATUS "swell: PoCL alone (no Intel OpenCL runtime in ${SWELL_INTEL_OPENCL_DIR})")
endif()

add_executable(swell host/main.cpp)
target_link_libraries(swell PRIVATE swell_core)
target_compile_options(swell PRIVATE -Wall -Wextra)
set_target_properties(swell PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# The Python module `swell` (python/), for SWELL_PYTHON_EXECUTABLE (Debian's /usr/bin/python3).
# Not in the sanitizer build: an instrumented module cannot load into Debian's uninstrumented
# Python (AddressSanitizer's runtime must come first), and its C++ is swell_core's, which the
# sanitizer suite checks through the other tests (docs/testing.md).
option(SWELL_BUILD_PYTHON "Build the Python module (needs pybind11)" ON)
if(SWELL_BUILD_PYTHON AND NOT SWELL_BUILD_FUZZERS AND NOT SWELL_SANITIZE)
  add_subdirectory(python)
endif()

if(SWELL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
