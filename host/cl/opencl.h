// The one place that includes the Khronos C++ bindings, so every file agrees on their settings
// (CL_HPP_* are set in CMakeLists.txt).
#pragma once

#include <CL/opencl.hpp>
