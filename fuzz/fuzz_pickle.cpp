// fuzz/fuzz_pickle.cpp — libFuzzer target: the pickle reader (gltf/scene_state.h), what a
// Dask worker runs on bytes it receives. The first byte picks the reader (0 scene,
// 1 environment, 2 camera, 3 light; modulo 4), the rest are its bytes. A scene that
// deserialize_scene accepts must serialize again and come back (a round trip its own
// reader refuses is a finding: abort).
// Seeds: with MICROSCULPT_FUZZ_SEEDS=DIR the target writes real states into DIR and exits
// (scripts/fuzz.sh): the demo scene (an environment, a texture field on the disc, an
// edited vertex field), a plane with a two-tile UDIM texture field, and one environment,
// camera and light.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "edit/field_setup.h"
#include "field/tangent.h"
#include "fuzz_support.h"
#include "gltf/gltf_import.h"
#include "gltf/scene_state.h"
#include "scene/demo_scene.h"
#include "scene/procedural.h"

namespace {

using namespace microsculpt;

int find_mesh(const Scene &s, const std::string &prefix) {
    for (size_t i = 0; i < s.meshes.size(); ++i)
        if (s.meshes[i].name.rfind(prefix, 0) == 0) return int(i);
    return -1;
}

Scene demo_scene() {
    Scene s = load_gltf(write_demo_scene(fuzz::scratch().file("demo")).gltf);
    s.environment = std::make_shared<EnvironmentMap>(make_studio_environment(16));
    int d = find_mesh(s, "disc");
    if (d >= 0) {
        s.meshes[size_t(d)].texture_field = make_texture_field(s, d, 8);
        s.meshes[size_t(d)].field_edited = true;
    }
    int sp = find_mesh(s, "sphere");
    if (sp >= 0) {
        Mesh &m = s.meshes[size_t(sp)];
        for (size_t i = 0; i < m.vertex_count(); ++i) m.strength[i] = 0.5f;
        m.field_edited = true;
    }
    return s;
}

Scene udim_scene() {
    Scene s;
    s.meshes.push_back(make_plane(2.f, 3));
    Mesh &plane = s.meshes.back();
    plane.name = "plane/0";
    for (Vec2f &uv : plane.uv0) uv.x *= 2.f;  // spans tiles 1001 and 1002
    plane.tangents = generate_tangents(plane.positions, plane.normals, plane.uv0, plane.indices);
    plane.direction =
        uv_tangent_directions(plane.positions, plane.normals, plane.uv0, plane.indices);
    plane.loaded_direction = plane.direction;
    s.instances.push_back(Instance{0, Mat4f(1.f), -1});
    plane.texture_field = make_texture_field(s, 0, 4, true);
    plane.texture_field.tile_texels(1)[3] = Vec3f(0, 1, 0);
    plane.field_edited = true;
    s.lights.push_back(Light::point(Vec3f(1, 2, 3), Color3f(5.f)));
    return s;
}

void write_seed(const std::string &dir, const std::string &name, char kind,
                const std::string &bytes) {
    std::string s = kind + bytes;
    fuzz::scratch();  // the warning sink
    std::FILE *f = std::fopen((dir + "/" + name).c_str(), "wb");
    if (!f || std::fwrite(s.data(), 1, s.size(), f) != s.size()) std::abort();
    std::fclose(f);
}

void write_seeds(const std::string &dir) {
    std::filesystem::create_directories(dir);
    write_seed(dir, "demo_scene", 0, serialize_scene(demo_scene()));
    write_seed(dir, "udim_scene", 0, serialize_scene(udim_scene()));
    write_seed(dir, "sphere_scene", 0, serialize_scene(make_anisotropic_sphere_scene(4)));
    write_seed(dir, "environment", 1,
               serialize_environment(EnvironmentMap(make_studio_environment(8), 0.5f, 2.f, true)));
    Camera cam = Camera::look_at(Vec3f(1, 2, 3), Vec3f(0), Vec3f(0, 1, 0), 0.8f);
    cam.name = "cam";
    write_seed(dir, "camera", 2, serialize_camera(cam));
    Light spot = Light::spot(Vec3f(0, 3, 2), Vec3f(0, -1, 0), 0.1f, 0.4f, Color3f(9, 8, 7));
    spot.name = "spot";
    write_seed(dir, "light", 3, serialize_light(spot));
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int *, char ***) {
    if (const char *dir = std::getenv("MICROSCULPT_FUZZ_SEEDS")) {
        write_seeds(dir);
        std::exit(0);
    }
    fuzz::scratch();
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    if (size < 1) return 0;
    const std::string bytes(reinterpret_cast<const char *>(data) + 1, size - 1);
    try {
        switch (data[0] % 4) {
        case 0: {
            Scene scene = deserialize_scene(bytes);
            std::string again;
            try {
                again = serialize_scene(scene);
            } catch (const Error &) {
                return 0;  // e.g. an export refusing what the state holds: a clean refusal
            }
            try {
                deserialize_scene(again);
            } catch (const Error &e) {
                std::fprintf(stderr, "pickle round trip: the state does not load: %s\n", e.what());
                std::abort();
            }
            break;
        }
        case 1: deserialize_environment(bytes); break;
        case 2: deserialize_camera(bytes); break;
        default: deserialize_light(bytes); break;
        }
    } catch (const Error &) {
    }
    return 0;
}
