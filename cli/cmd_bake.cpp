// cli/cmd_bake.cpp — `microsculpt bake`: one mesh's direction field as a tangent-map
// texture (edit/tangent_map.h), optionally the whole scene as glTF with the baked
// anisotropy textures (gltf/gltf_export.h). Its benchmark is `microsculpt bench bake`
// (bench/bench_bake.cpp).
// Bad input (no UVs, an unknown mesh, a size outside 1..kMaxImageSide, an unwritable output)
// throws microsculpt::Error before anything is written: exit 1, one line, no file.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "commands.h"
#include "edit/tangent_map.h"
#include "gltf/gltf_export.h"
#include "gltf/gltf_import.h"
#include "scene/demo_scene.h"
#include "scene/procedural.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/image_io.h"
#include "util/limits.h"

namespace microsculpt::cli {

namespace {

struct BakeArgs {
    SceneOptions scene;
    std::string mesh;
    int size = BakeOptions{}.size;
    std::string encoding = to_string(BakeOptions{}.encoding);
    bool grooves = false;
    int padding = BakeOptions{}.padding;
    int supersample = BakeOptions{}.supersample;
    bool udim = false;
    bool material_rotation = false;
    std::string exr_type = "half";
    int png_bits = TangentMapWriteOptions{}.png_bits;
    int threads = 0;
    std::string output;
    std::string gltf;
};

/// The mesh to bake: --mesh, else the first mesh with UVs whose material is anisotropic,
/// else the first mesh with UVs.
int choose_mesh(const Scene &scene, const std::string &name) {
    if (!name.empty()) return find_mesh(scene, name);
    int first_uv = -1;
    for (size_t i = 0; i < scene.meshes.size(); ++i) {
        const Mesh &m = scene.meshes[i];
        if (m.uv0.empty()) continue;
        if (first_uv < 0) first_uv = int(i);
        if (scene.material_of(m).has_anisotropy) return int(i);
    }
    if (first_uv >= 0) return first_uv;
    throw Error(scene.path + ": no mesh has TEXCOORD_0 (UVs); baking needs them");
}

int run_bake(const BakeArgs &a) {
    if (a.size < 1 || a.size > kMaxImageSide)
        throw Error("--size " + std::to_string(a.size) + ": must be in 1.." +
                    std::to_string(kMaxImageSide));
    // The map (4 floats a texel) and its coverage/accumulation buffers, before the load.
    check_image_budget(a.size, a.size, 8, "--size " + std::to_string(a.size));
    if (a.padding < 0 || a.padding > kMaxBakePadding)
        throw Error("--padding " + std::to_string(a.padding) + ": must be in 0.." +
                    std::to_string(kMaxBakePadding));
    if (a.supersample < 1 || a.supersample > kMaxBakeSupersample)
        throw Error("--supersample " + std::to_string(a.supersample) + ": must be in 1.." +
                    std::to_string(kMaxBakeSupersample));
    if (a.png_bits != 8 && a.png_bits != 16)
        throw Error("--png-bits " + std::to_string(a.png_bits) + ": must be 8 or 16");
    if (a.exr_type != "half" && a.exr_type != "float")
        throw Error("--exr-type '" + a.exr_type + "': must be half or float");
    std::string ext = file_extension(a.output);
    if (ext != ".exr" && ext != ".png")
        throw Error(a.output + ": the tangent map is written as .exr or .png");
    if (!a.gltf.empty()) {
        std::string gext = file_extension(a.gltf);
        if (gext != ".gltf" && gext != ".glb")
            throw Error(a.gltf + ": the scene is written as .gltf or .glb");
        check_output_directory(a.gltf);
    }
    check_output_directory(a.output);
    BakeOptions o;
    o.size = a.size;
    o.encoding = parse_tangent_encoding(a.encoding);
    o.grooves = a.grooves;
    o.padding = a.padding;
    o.supersample = a.supersample;
    o.udim = a.udim;
    o.relative_to_material_rotation = a.material_rotation;
    o.threads = a.threads;

    refuse_overwriting_inputs(a.output, {a.scene.scene_path, a.scene.env_path, a.gltf});
    refuse_overwriting_inputs(a.gltf, {a.scene.scene_path, a.scene.env_path});
    Scene scene = load_scene(a.scene);
    int mi = choose_mesh(scene, a.mesh);
    const Mesh &mesh = scene.meshes[size_t(mi)];
    BakeResult r = bake_tangent_map(scene, mi, o);
    // Every file written against every file read (the scene's buffers and images too).
    for (const BakedTile &t : r.tiles)
        refuse_overwriting_inputs(a.udim ? udim_path(a.output, t.udim) : a.output, scene.files);
    refuse_overwriting_inputs(a.gltf, scene.files);
    TangentMapWriteOptions wo;
    wo.exr_type = a.exr_type == "float" ? ExrPixelType::Float : ExrPixelType::Half;
    wo.png_bits = a.png_bits;
    std::vector<std::string> written;
    if (!a.gltf.empty()) {
        // The tangent map and the glTF set are one transaction: all files or none.
        GltfExportOptions go;
        go.texture_size = a.size;
        go.supersample = a.supersample;
        go.padding = a.padding;
        // `maps` removes the temporaries when the export fails before taking them over.
        AtomicFileSet maps;
        written = write_tangent_map_into(&maps, a.output, r, a.udim, wo);
        go.with_files = maps.files();
        go.protect = scene.files;
        save_gltf(scene, a.gltf, go);
        maps.release();
    } else {
        written = write_tangent_map(a.output, r, a.udim, wo);
    }
    std::printf(
        "baked mesh '%s' (%zu triangles, field from %s%s): %d x %d %s%s, "
        "%zu tile%s, %llu texels covered, %llu padded, %.3f s\n",
        mesh.name.c_str(), mesh.triangle_count(), to_string(mesh.field_source),
        mesh.field_edited ? ", edited" : "", a.size, a.size, a.encoding.c_str(),
        a.grooves ? " (grooves)" : "", r.tiles.size(), r.tiles.size() == 1 ? "" : "s",
        (unsigned long long)r.covered_texels, (unsigned long long)r.padded_texels, r.seconds);
    for (const std::string &p : written) std::printf("  wrote %s\n", p.c_str());
    if (!a.gltf.empty()) std::printf("  wrote %s\n", a.gltf.c_str());
    return 0;
}

}  // namespace

void register_bake(CLI::App &app, std::function<int()> *run) {
    auto a = std::make_shared<BakeArgs>();
    CLI::App *sub = app.add_subcommand("bake", "bake a mesh's direction field to a tangent map");
    add_scene_options(sub, &a->scene);
    sub->add_option("--mesh", a->mesh,
                    "mesh to bake, NAME or NAME/PRIMITIVE (default: the "
                    "first anisotropic mesh with UVs)");
    sub->add_option("--size", a->size, "texture side in texels")->capture_default_str();
    sub->add_option("--encoding", a->encoding,
                    "khr (RG = stretch direction, B = strength; default), rotation "
                    "(angle CCW from T, [0,1] = 0-360 deg) or object (object space)");
    sub->add_flag("--grooves", a->grooves, "store groove directions instead of stretch");
    sub->add_option("--padding", a->padding, "chart padding in texels")->capture_default_str();
    sub->add_option("--supersample", a->supersample, "k: k x k samples per texel")
        ->capture_default_str();
    sub->add_flag("--udim", a->udim, "UDIM tiles OUT.<1001+>.ext for UVs outside [0,1]^2");
    sub->add_flag("--material-rotation", a->material_rotation,
                  "store directions relative to the material's anisotropyRotation");
    sub->add_option("--exr-type", a->exr_type, "EXR pixels: half (default) or float");
    sub->add_option("--png-bits", a->png_bits, "PNG bit depth: 8 or 16")->capture_default_str();
    add_threads_option(sub, &a->threads);
    sub->add_option("-o,--output", a->output, "output tangent map (.exr or .png)")->required();
    sub->add_option("--gltf", a->gltf,
                    "also write the scene as glTF (.gltf or .glb) with "
                    "the baked anisotropy textures");
    sub->callback([run, a] { *run = [a] { return run_bake(*a); }; });
}

}  // namespace microsculpt::cli
