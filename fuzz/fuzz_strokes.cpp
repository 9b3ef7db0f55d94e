// fuzz/fuzz_strokes.cpp — libFuzzer target: parse_strokes on arbitrary text (masks named
// in it are read from the scratch folder: m.png is a valid 64×48 mask, a.png a 4×4 image),
// then resolve_strokes against a small scene with a camera "cam" and one light.
#include "edit/stroke.h"
#include "fuzz_support.h"
#include "scene/procedural.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    using namespace microsculpt;
    static Scene scene = [] {
        Scene s = make_anisotropic_sphere_scene(8);
        Camera cam = Camera::look_at(Vec3f(0, 0, 4), Vec3f(0), Vec3f(0, 1, 0), 0.7f);
        cam.name = "cam";
        s.cameras.push_back(cam);
        s.lights.push_back(Light::point(Vec3f(1, 2, 3), Color3f(10.f)));
        return s;
    }();
    std::string text(reinterpret_cast<const char *>(data), size);
    try {
        StrokeFile f = parse_strokes(text, "fuzz.json", fuzz::scratch().dir());
        resolve_strokes(&f, scene);
    } catch (const Error &) {
    }
    return 0;
}
