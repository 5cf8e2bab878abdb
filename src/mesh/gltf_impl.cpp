// The one definition of tinygltf's implementation (Debian ships it header-only for this use).
// Image decoding and encoding are compiled out (TINYGLTF_NO_STB_IMAGE, TINYGLTF_NO_STB_IMAGE_WRITE,
// TINYGLTF_NO_EXTERNAL_IMAGE, set on the sandref_tinygltf target for every file that includes
// the header): sandref reads meshes only, so no image decoder is reachable from a glTF file.
// JSON is Debian's nlohmann-json, which the header includes as <nlohmann/json.hpp>.
#define TINYGLTF_IMPLEMENTATION
#include <tiny_gltf.h>
