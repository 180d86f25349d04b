// The fuzz build compiles tinygltf from its header, so the fuzzer instruments (and checks) its
// parser too, instead of linking Debian's prebuilt library. Without stb_image: swell decodes every
// image through OpenImageIO (scene/gltf_loader.cpp gives tinygltf its own image callback). Debian's
// header includes <nlohmann/json.hpp> itself.
#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#include <tiny_gltf.h>
