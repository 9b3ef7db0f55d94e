// cli/cmd_info.cpp — `microsculpt info`: what a scene contains.
#include <cstdio>
#include <string>

#include "commands.h"
#include "edit/field_setup.h"
#include "gltf/gltf_import.h"
#include "scene/area_light.h"

namespace microsculpt::cli {

namespace {

const char *light_type(LightType t) {
    switch (t) {
    case LightType::Point: return "point";
    case LightType::Spot: return "spot";
    case LightType::Directional: return "directional";
    }
    return "?";
}

int run_info(const std::string &path) {
    Scene scene = load_gltf(path);
    Bounds3f b = scene.bounds();
    std::printf("scene %s\n", path.c_str());
    std::printf("bounds [%g %g %g] – [%g %g %g]\n", b.min.x, b.min.y, b.min.z, b.max.x, b.max.y,
                b.max.z);
    std::printf(
        "meshes %zu, instances %zu, materials %zu, textures %zu, lights %zu, "
        "cameras %zu\n",
        scene.meshes.size(), scene.instances.size(), scene.materials.size(), scene.textures.size(),
        scene.lights.size(), scene.cameras.size());
    for (size_t i = 0; i < scene.meshes.size(); ++i) {
        const Mesh &m = scene.meshes[i];
        const Material &mat = scene.material_of(m);
        std::printf(
            "  mesh %zu '%s': %zu vertices, %zu triangles, uv %s, tangents %s, "
            "material '%s'%s, field from %s%s\n",
            i, m.name.c_str(), m.vertex_count(), m.triangle_count(), m.uv0.empty() ? "no" : "yes",
            m.tangents.empty() ? "none" : (m.had_tangents ? "file" : "generated"), mat.name.c_str(),
            mat.has_anisotropy
                ? (" (anisotropy " + std::to_string(mat.anisotropy_strength) + ")").c_str()
                : "",
            to_string(m.field_source), m.field_edited ? " (edited)" : "");
        // Where sculpt puts the field by default (DESIGN §3).
        FieldPlan plan = plan_field(scene, int(i), FieldChoice());
        if (plan.kind == FieldKind::Texture && !plan.udim_tiles.empty()) {
            std::string tiles;
            for (int t : plan.udim_tiles) tiles += (tiles.empty() ? "" : ",") + std::to_string(t);
            std::printf("    field: texture %dx%d ×%zu tiles (%s) (%s)\n", plan.size, plan.size,
                        plan.udim_tiles.size(), tiles.c_str(), plan.reason.c_str());
            if (plan.udim_straddling > 0)
                std::printf(
                    "    uv: %zu triangle(s) cross a UDIM tile border (each belongs "
                    "to the tile of its uv centroid)\n",
                    plan.udim_straddling);
        } else if (plan.kind == FieldKind::Texture) {
            std::printf("    field: texture %dx%d (%s)\n", plan.size, plan.size,
                        plan.reason.c_str());
        } else
            std::printf("    field: vertex, %zu vertices (%s)\n", m.vertex_count(),
                        plan.reason.c_str());
    }
    for (size_t i = 0; i < scene.lights.size(); ++i) {
        const Light &l = scene.lights[i];
        std::printf("  light %zu '%s': %s, intensity (%g %g %g)\n", i, l.name.c_str(),
                    light_type(l.type), l.intensity.x, l.intensity.y, l.intensity.z);
    }
    // Area lights: the emissive triangles, grouped by instance, with their power
    // (luminance flux, the figure light selection uses).
    const std::vector<InstanceGeometry> geometry = build_world_geometry(scene);
    const AreaLights area(scene, geometry);
    std::vector<size_t> count(scene.instances.size(), 0);
    std::vector<double> power(scene.instances.size(), 0.0);
    for (const AreaLight &l : area.lights()) {
        ++count[size_t(l.instance)];
        power[size_t(l.instance)] += l.power;
    }
    for (size_t i = 0; i < count.size(); ++i)
        if (count[i])
            std::printf(
                "  area light: instance %zu (mesh '%s'), %zu emissive triangles, "
                "power %g\n",
                i, scene.meshes[size_t(scene.instances[i].mesh)].name.c_str(), count[i], power[i]);
    for (const Camera &c : scene.cameras)
        std::printf("  camera '%s': eye (%g %g %g), yfov %g deg\n", c.name.c_str(), c.eye.x,
                    c.eye.y, c.eye.z, degrees(c.yfov));
    return 0;
}

}  // namespace

void register_info(CLI::App &app, std::function<int()> *run) {
    auto path = std::make_shared<std::string>();
    CLI::App *sub = app.add_subcommand("info", "print what a glTF scene contains");
    sub->add_option("scene", *path, "glTF 2.0 scene (.gltf or .glb)")->required();
    sub->callback([run, path] { *run = [path] { return run_info(*path); }; });
}

}  // namespace microsculpt::cli
