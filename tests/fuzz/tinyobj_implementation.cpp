// The fuzz build compiles tinyobjloader from its header, so the fuzzer instruments (and checks)
// its parser too, instead of linking Debian's prebuilt library.
#define TINYOBJLOADER_IMPLEMENTATION
#include <tiny_obj_loader.h>
