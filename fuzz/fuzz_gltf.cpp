// fuzz/fuzz_gltf.cpp — libFuzzer target: load_gltf on arbitrary bytes, as a .glb when they
// start with the GLB magic, else as a .gltf (external URIs may name a.bin / a.png).
#include <cstring>

#include "fuzz_support.h"
#include "gltf/gltf_import.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    using namespace microsculpt;
    bool glb = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
    std::string path = fuzz::scratch().write(glb ? "in.glb" : "in.gltf", data, size);
    try {
        Scene s = load_gltf(path);
    } catch (const Error &) {
    }
    return 0;
}
