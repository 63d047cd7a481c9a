// tinygltf compiled into the fuzz build (Debian's shared library is not instrumented), without
// its image codecs: our loader never decodes images.
#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#include <tiny_gltf.h>
