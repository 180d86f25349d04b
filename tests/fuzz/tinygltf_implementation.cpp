// The fuzz build compiles tinygltf from its header, so the fuzzer instruments (and checks) its
// parser too, instead of linking Debian's prebuilt library. Without stb_image (CMakeLists.txt
// defines TINYGLTF_NO_STB_IMAGE for swell_core): swell decodes every image through OpenImageIO
// (scene/gltf_loader.cpp gives tinygltf its own image callback). Debian's header includes
// <nlohmann/json.hpp> itself.
#define TINYGLTF_IMPLEMENTATION
#include <tiny_gltf.h>
