// fuzz/fuzz_export.cpp — libFuzzer target: the export round trip. Whatever load_gltf
// accepts is written back (.gltf + .bin, or .glb, by the input's kind) and must load
// again; an export that its own loader refuses is a finding (abort).
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "fuzz_support.h"
#include "gltf/gltf_export.h"
#include "gltf/gltf_import.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    using namespace microsculpt;
    bool glb = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
    std::string path = fuzz::scratch().write(glb ? "in.glb" : "in.gltf", data, size);
    Scene scene;
    try {
        scene = load_gltf(path);
    } catch (const Error &) {
        return 0;  // refused input: the loader's business (fuzz_gltf)
    }
    GltfExportOptions o;
    o.texture_size = 16;
    o.supersample = 1;
    o.padding = 2;
    std::string out = fuzz::scratch().file(glb ? "out.glb" : "out.gltf");
    try {
        save_gltf(scene, out, o);
    } catch (const Error &) {
        return 0;  // e.g. a texture that cannot be re-encoded: a clean refusal
    }
    try {
        Scene back = load_gltf(out);
        if (back.meshes.size() != scene.meshes.size()) {
            std::fprintf(stderr, "export round trip: %zu meshes became %zu\n", scene.meshes.size(),
                         back.meshes.size());
            std::abort();
        }
    } catch (const Error &e) {
        std::fprintf(stderr, "export round trip: the export does not load: %s\n", e.what());
        std::abort();
    }
    return 0;
}
