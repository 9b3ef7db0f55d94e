// fuzz/fuzz_serve_request.cpp — libFuzzer target: the bodies of `microsculpt serve`'s POST
// routes, through the very function the HTTP handler calls (cli/serve/requests.h post()),
// without a socket, on a Session over a small scene made in memory: a brushed sphere
// (vertex field) above a plane with a 16² texture field, one point light and a glTF-style
// camera "front" (64×36 preview, one sample, one thread; saves bake 16² maps into the
// scratch folder).
// An input is up to 8 requests, one a line: the line's first byte names the route
// (s /api/strokes, u /api/undo, r /api/redo, v /api/view, w /api/save; any other byte: the
// route of its value modulo 5), the rest of the line is the body. Each input gets a new
// session, so a crash replays from its input alone. A reply must be 200, 400 or 409 with
// a JSON object that dumps as the server sends it; anything else escaping (a crash, a
// sanitizer report, an exception other than microsculpt::Error) is a finding.
// MICROSCULPT_FUZZ_VERBOSE=1 prints every reply (to read a crash input's requests).
// Seeds: with MICROSCULPT_FUZZ_SEEDS=DIR the target writes request sequences into DIR and
// exits (scripts/fuzz_lib.sh): strokes of every tool on both meshes, undo/redo, views (the
// glTF camera, a look-at, the overlay), saves and refused bodies.
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "edit/field_setup.h"
#include "fuzz_support.h"
#include "scene/procedural.h"
#include "serve/requests.h"

namespace {

using namespace microsculpt;

const Scene &scene() {
    static const Scene scene = [] {
        Scene s = make_anisotropic_sphere_scene(12);
        s.meshes[0].name = "sphere";
        Mesh plane = make_plane(3.f, 4);
        plane.name = "plane";
        plane.material = 0;
        s.meshes.push_back(std::move(plane));
        Mat4f below(1.f);
        below[3] = Vec4f(0, -1.1f, 0, 1);
        s.instances.push_back(Instance{1, below, -1});
        s.meshes[1].texture_field = make_texture_field(s, 1, 16);
        Camera cam = Camera::look_at(Vec3f(0, 0.8f, 4), Vec3f(0, -0.3f, 0), Vec3f(0, 1, 0), 0.8f);
        cam.name = "front";
        s.cameras.push_back(cam);
        s.lights.push_back(Light::point(Vec3f(1, 3, 3), Color3f(20.f)));
        return s;
    }();
    return scene;
}

serve::SessionOptions session_options() {
    serve::SessionOptions o;
    o.out_dir = fuzz::scratch().file("serve_out");
    std::filesystem::create_directories(o.out_dir);
    o.threads = 1;
    o.render.width = 64;
    o.render.height = 36;
    o.render.max_spp = 1;
    o.render.max_depth = 2;
    o.render.threads = 1;
    o.snapshot_budget_bytes = size_t(1) << 20;
    o.save.texture_size = 16;
    o.save.supersample = 1;
    o.save.padding = 2;
    return o;
}

const std::string &route_of(unsigned char c) {
    const char *names = "survw";
    const char *at = c ? std::strchr(names, c) : nullptr;
    static const std::vector<std::string> by_letter{"/api/strokes", "/api/undo", "/api/redo",
                                                    "/api/view", "/api/save"};
    if (at) return by_letter[size_t(at - names)];
    return serve::post_routes()[c % serve::post_routes().size()];
}

void write_seeds(const std::string &dir) {
    const std::string highlight =
        R"(s{"tool": "highlight", "light": 0, "radius": 3, "hardness": 0.5, "strength": 1.0, )"
        R"("points": [[28, 12], [30, 13], [32, 14], [34, 13], [36, 12]]})";
    const std::string comb =
        R"(s{"tool": "comb", "radius": 2, "hardness": 0.6, "points": [[20, 30], [26, 29], )"
        R"([32, 30], [38, 29], [44, 30]]})";
    const std::string seeds[] = {
        highlight,
        comb + "\nu\nr\nu",
        highlight + "\n" + comb + "\nw{\"dir\": \"take1\"}",
        R"(s{"tool": "highlight", "light": "auto", "radius": 2, "points": [[30, 16], [34, 17]]})"
        "\nw{}",
        R"(v{"camera": {"eye": [0, 1, 5], "target": [0, 0, 0], "yfov_deg": 40}})"
        "\n" +
            comb + "\nv{\"camera\": \"front\", \"overlay\": true}\n" + highlight,
        R"(s{"tool": "smooth", "radius": 4, "points": [[10, 28], [50, 30]]})"
        "\n"
        R"(s{"tool": "strength", "value": 0.5, "radius": 3, "points": [[32, 14]]})"
        "\n"
        R"(s{"tool": "erase", "radius": 3, "points": [[32, 14]]})",
        R"(s{"tool": "align_all", "light": {"direction": [0, 1, 0]}})"
        "\n"
        R"(s{"tool": "suppress", "light": "brightest", "radius": 5, "points": [[32, 12]]})"
        "\nu\nu\nr",
        "w{\"dir\": \"../x\"}\nv{\"zoom\": 2}\ns[1]\nsnot json\nu",
    };
    std::filesystem::create_directories(dir);
    int k = 0;
    for (const std::string &s : seeds) {
        std::FILE *f = std::fopen((dir + "/seed" + std::to_string(k++)).c_str(), "wb");
        if (!f || std::fwrite(s.data(), 1, s.size(), f) != s.size()) std::abort();
        std::fclose(f);
    }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int *, char ***) {
    if (const char *dir = std::getenv("MICROSCULPT_FUZZ_SEEDS")) {
        write_seeds(dir);
        std::exit(0);
    }
    fuzz::scratch();
    scene();
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    static const serve::SessionOptions options = session_options();
    static const bool verbose = std::getenv("MICROSCULPT_FUZZ_VERBOSE") != nullptr;
    const std::string input(reinterpret_cast<const char *>(data), size);
    serve::Session session(scene(), "front", options);
    size_t begin = 0;
    for (int k = 0; k < 8 && begin < input.size(); ++k) {
        size_t end = input.find('\n', begin);
        if (end == std::string::npos) end = input.size();
        const std::string &route = route_of(static_cast<unsigned char>(input[begin]));
        const std::string body = input.substr(begin + 1, end - begin - 1);
        begin = end + 1;
        serve::Reply reply = serve::post(session, route, body);
        if ((reply.status != 200 && reply.status != 400 && reply.status != 409) ||
            !reply.body.is_object()) {
            std::fprintf(stderr, "%s: reply %d %s\n", route.c_str(), reply.status,
                         reply.body.dump().c_str());
            std::abort();
        }
        const std::string text = serve::reply_text(reply.body);  // what server.cpp sends
        if (verbose)
            std::fprintf(stderr, "%s -> %d %s\n", route.c_str(), reply.status, text.c_str());
    }
    return 0;
}
