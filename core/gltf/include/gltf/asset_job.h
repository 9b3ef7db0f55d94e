// gltf/asset_job.h — one asset through sculpt (and bake): the per-asset work of
// `microsculpt sculpt` and of every task of `python -m microsculpt.batch` (DESIGN §8, §9).
//
// run_asset_job(job, hooks) runs in stages; AssetJobResult::failed_in names the one an
// error stopped:
//   load     read the stroke file (edit/stroke.h load_strokes: it is cheap, so its errors
//            come before a long load); refuse every output that is an input (the scene,
//            job.inputs, the stroke file, its masks; util/overwrite_guard.h); load the asset
//            (hooks.load: the glTF with its environment and extra lights);
//   strokes  resolve the strokes against the scene and replay them (edit/replay.h) through
//            the ray queries hooks.make_queries builds over the loaded scene;
//   save     hooks.before_save (sculpt --render renders there, so that a failed render
//            leaves no glTF), then the edited scene is written (gltf/gltf_export.h
//            save_gltf) and the files it wrote listed: the .gltf and the buffers and images
//            it names, or the .glb;
//   bake     with bake.size > 0: the written scene is loaded again and every mesh the
//            strokes edited (Mesh::field_edited) is baked from it as `microsculpt bake OUT
//            --mesh MESH --size SIZE --encoding ENC [--udim] -o
//            <dir>/<stem>.<label>.tangent.<ext>` bakes it (edit/tangent_map.h, the bake
//            command's defaults: padding 16, 2×2 supersampling, stretch directions, PNG
//            16-bit or EXR half); <dir>/<stem> is the output without its extension and
//            <label> mesh_file_label. A mesh without TEXCOORD_0 is listed as not baked.
// The files are byte for byte those of `microsculpt sculpt` and `microsculpt bake`: the same
// functions write them. Output paths in the result are relative to the output's folder.
// Errors: a microsculpt::Error (bad input) ends the job and is returned in the result
// (error, failed_in), so that a batch reports it and goes on; any other exception
// propagates. What a stage wrote before a later one failed stays (the edited scene when a
// bake fails), as after `sculpt` and a failing `bake`.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "edit/replay.h"
#include "edit/tangent_map.h"
#include "scene/scene.h"
#include "scene/scene_queries.h"

namespace microsculpt {

struct AssetBakeOptions {
    int size = 0;  ///< side of the tangent maps, 1..kMaxImageSide; 0: no bake
    TangentEncoding encoding = TangentEncoding::Khr;
    bool udim = false;               ///< UDIM tiles <name>.<1001+>.<ext> (`bake --udim`)
    std::string extension = ".png";  ///< ".png" (16-bit) or ".exr" (half)
};

struct AssetJob {
    std::string scene_path;    ///< the asset (.gltf, .glb), loaded by AssetJobHooks::load
    std::string strokes_path;  ///< the stroke file (masks relative to its folder)
    std::string output;        ///< the edited scene (.gltf or .glb)
    /// Further files the job reads (the environment map): never overwritten.
    std::vector<std::string> inputs;
    /// Files the caller writes besides the job's (sculpt --render): refused as well when
    /// they are inputs.
    std::vector<std::string> other_outputs;
    ReplayOptions replay;  ///< field placement, threads (also the bake's), verbose summaries
    AssetBakeOptions bake;
};

struct AssetJobHooks {
    /// Loads the asset at AssetJob::scene_path with its environment and extra lights.
    std::function<Scene()> load;
    /// The ray queries of a loaded scene (the tracer's Embree queries; tests pass fakes).
    std::function<std::unique_ptr<SceneQueries>(const Scene &)> make_queries;
    /// Optional: called with the edited scene, the resolved strokes and the replay's result
    /// before anything is written; an Error it throws fails the job in stage "save" with
    /// nothing written.
    std::function<void(const Scene &, const StrokeFile &, const ReplayResult &)> before_save;
};

struct BakedMesh {
    std::string mesh;  ///< its name
    std::string path;  ///< the tangent map's file name (for UDIM, before the tile number)
};
struct UnbakedMesh {
    std::string mesh;
    std::string reason;  ///< e.g. "no TEXCOORD_0 (UVs)"
};

struct AssetJobResult {
    std::string error;      ///< empty on success, else the Error's message
    std::string failed_in;  ///< the stage that failed: "load", "strokes", "save" or "bake"
    /// (stage, wall seconds) of every stage that ran, in order (the failed one included).
    std::vector<std::pair<std::string, double>> seconds;
    ReplayResult replay;
    std::vector<std::string> outputs;  ///< files written, relative to the output's folder
    std::vector<BakedMesh> baked;
    std::vector<UnbakedMesh> not_baked;
};

/// Runs the job (see the top of this file). Throws only what is not an Error; an Error is
/// returned in the result.
AssetJobResult run_asset_job(const AssetJob &job, const AssetJobHooks &hooks);

/// The name of mesh `mi` in bake file names: every character outside [A-Za-z0-9._-]
/// becomes '_' (one per UTF-8 character: "sphere/0" → "sphere_0"), and a label that two
/// meshes of the scene share gets ".<mi>" appended.
std::string mesh_file_label(const Scene &scene, int mi);

}  // namespace microsculpt
