# The Python module `swell` (module.cpp, with the type stubs swell.pyi): the render, the devices,
# compare and the denoiser of swell_core, from Python. Built into build/python/ for
# SWELL_PYTHON_EXECUTABLE (Debian's /usr/bin/python3 by default, which pybind11-dev and
# python3-numpy serve); under scikit-build-core (`pip install .`) for the Python that runs pip.
if(NOT SKBUILD)
  if(EXISTS /usr/bin/python3)
    set(SWELL_PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is for")
  endif()
  if(SWELL_PYTHON_EXECUTABLE)
    set(Python_EXECUTABLE ${SWELL_PYTHON_EXECUTABLE})
  endif()
endif()
find_package(Python COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG QUIET)
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "swell: the Python module is not built (needs pybind11-dev and python3-dev)")
  return()
endif()
message(STATUS "swell: Python module for ${Python_EXECUTABLE} (pybind11 ${pybind11_VERSION})")

# NO_EXTRAS: no link-time optimisation of all of swell_core at every link.
pybind11_add_module(swell_python NO_EXTRAS module.cpp)
target_link_libraries(swell_python PRIVATE swell_core)
target_compile_options(swell_python PRIVATE -Wall -Wextra -Wno-missing-field-initializers)
set_target_properties(swell_python PROPERTIES OUTPUT_NAME swell
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
# The stubs beside the module, where type checkers and IDEs look for them.
configure_file(swell.pyi ${CMAKE_BINARY_DIR}/python/swell.pyi COPYONLY)
set(SWELL_PYTHON_MODULE_DIR ${CMAKE_BINARY_DIR}/python PARENT_SCOPE)
set(SWELL_PYTHON_EXECUTABLE_FOUND ${Python_EXECUTABLE} PARENT_SCOPE)
install(TARGETS swell_python LIBRARY DESTINATION .)
install(FILES swell.pyi DESTINATION .)
