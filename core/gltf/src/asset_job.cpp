// core/gltf/src/asset_job.cpp — one asset through sculpt and bake (gltf/asset_job.h): the
// stages, the list of files a saved glTF wrote, and the bake of every edited mesh.
#include "gltf/asset_job.h"

#include <chrono>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "gltf/gltf_export.h"
#include "gltf/gltf_import.h"
#include "util/budget.h"
#include "util/error.h"
#include "util/image_io.h"
#include "util/limits.h"
#include "util/overwrite_guard.h"

namespace microsculpt {

namespace fs = std::filesystem;

namespace {

/// The stage running, and the wall time of each stage into the result as it ends.
class Stages {
  public:
    explicit Stages(AssetJobResult *result) : m_result(result) {}
    void begin(const char *name) {
        end();
        m_name = name;
        m_start = std::chrono::steady_clock::now();
        m_open = true;
    }
    void end() {
        if (!m_open) return;
        m_result->seconds.emplace_back(
            m_name,
            std::chrono::duration<double>(std::chrono::steady_clock::now() - m_start).count());
        m_open = false;
    }
    const std::string &name() const { return m_name; }

  private:
    AssetJobResult *m_result;
    std::string m_name;
    std::chrono::steady_clock::time_point m_start;
    bool m_open = false;
};

void check_bake_options(const AssetBakeOptions &b) {
    if (b.size == 0) return;
    if (b.size < 0 || b.size > kMaxImageSide)
        throw Error("bake size " + std::to_string(b.size) + ": must be in 1.." +
                    std::to_string(kMaxImageSide) + " (0: no bake)");
    // The map (4 floats a texel) and its coverage/accumulation buffers, as `bake` checks.
    check_memory_budget(uint64_t(b.size) * uint64_t(b.size), 8 * sizeof(float),
                        "bake size " + std::to_string(b.size) + ": a " + std::to_string(b.size) +
                            "x" + std::to_string(b.size) + " image");
    if (b.extension != ".png" && b.extension != ".exr")
        throw Error("bake format '" + b.extension + "': the tangent maps are .png or .exr");
}

/// The files save_gltf wrote for `path`: the .glb alone, or the .gltf and the buffers and
/// images its document names by relative URI (in document order: buffers, then images).
std::vector<std::string> written_files(const std::string &path) {
    std::vector<std::string> out{fs::path(path).filename().string()};
    if (file_extension(path) == ".glb") return out;
    std::ifstream in(path, std::ios::binary);
    nlohmann::json doc = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
    if (!doc.is_object()) throw Error(path + ": cannot read back the written glTF");
    for (const char *kind : {"buffers", "images"}) {
        if (!doc.contains(kind) || !doc[kind].is_array()) continue;
        for (const nlohmann::json &entry : doc[kind]) {
            if (!entry.is_object() || !entry.contains("uri") || !entry["uri"].is_string()) continue;
            std::string uri = entry["uri"].get<std::string>();
            if (!uri.empty() && uri.rfind("data:", 0) != 0) out.push_back(uri);
        }
    }
    return out;
}

/// The bake stage: every edited mesh of `edited` baked from the written scene.
void bake_edited(const Scene &edited, const AssetJob &job, const std::vector<std::string> &inputs,
                 AssetJobResult *res) {
    std::vector<int> meshes;
    for (size_t i = 0; i < edited.meshes.size(); ++i)
        if (edited.meshes[i].field_edited) meshes.push_back(int(i));
    if (meshes.empty()) return;
    const Scene written = load_gltf(job.output);
    const fs::path out = fs::path(job.output);
    const std::string stem = (out.parent_path() / out.stem()).string();
    BakeOptions o;
    o.size = job.bake.size;
    o.encoding = job.bake.encoding;
    o.udim = job.bake.udim;
    o.threads = job.replay.brush.threads;
    for (int mi : meshes) {
        const std::string &name = edited.meshes[size_t(mi)].name;
        const std::string path =
            stem + "." + mesh_file_label(edited, mi) + ".tangent" + job.bake.extension;
        if (size_t(mi) >= written.meshes.size() || written.meshes[size_t(mi)].uv0.empty()) {
            res->not_baked.push_back({name, "no TEXCOORD_0 (UVs)"});
            continue;
        }
        BakeResult r = bake_tangent_map(written, mi, o);
        for (const BakedTile &t : r.tiles)
            refuse_overwriting_inputs(job.bake.udim ? udim_path(path, t.udim) : path, inputs);
        for (const std::string &p : write_tangent_map(path, r, job.bake.udim))
            res->outputs.push_back(fs::path(p).filename().string());
        res->baked.push_back({name, fs::path(path).filename().string()});
    }
}

}  // namespace

std::string mesh_file_label(const Scene &scene, int mi) {
    auto label = [](const std::string &name) {
        std::string out;
        for (unsigned char c : name) {
            const bool keep = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') ||
                              (c >= '0' && c <= '9') || c == '.' || c == '_' || c == '-';
            if (keep)
                out += char(c);
            else if ((c & 0xC0) != 0x80)  // one '_' per UTF-8 character, not per byte
                out += '_';
        }
        return out;
    };
    const std::string own = label(scene.meshes[size_t(mi)].name);
    size_t same = 0;
    for (const Mesh &m : scene.meshes) same += label(m.name) == own;
    return same == 1 ? own : own + "." + std::to_string(mi);
}

AssetJobResult run_asset_job(const AssetJob &job, const AssetJobHooks &hooks) {
    AssetJobResult res;
    Stages stage(&res);
    try {
        stage.begin("load");
        check_bake_options(job.bake);
        StrokeFile strokes = load_strokes(job.strokes_path);
        std::vector<std::string> inputs{job.scene_path};
        inputs.insert(inputs.end(), job.inputs.begin(), job.inputs.end());
        inputs.push_back(job.strokes_path);
        const fs::path strokes_dir = fs::path(job.strokes_path).parent_path();
        for (const StrokeView &v : strokes.views)
            for (const Stroke &s : v.strokes)
                if (!s.mask_path.empty()) inputs.push_back((strokes_dir / s.mask_path).string());
        refuse_overwriting_inputs(job.output, inputs);
        for (const std::string &o : job.other_outputs) refuse_overwriting_inputs(o, inputs);
        Scene scene = hooks.load();
        // The files the scene was read from (buffers, images, environment) are inputs too.
        for (const std::string &f : scene.files) inputs.push_back(f);
        refuse_overwriting_inputs(job.output, inputs);
        for (const std::string &o : job.other_outputs) refuse_overwriting_inputs(o, inputs);

        stage.begin("strokes");
        resolve_strokes(&strokes, scene);
        std::unique_ptr<SceneQueries> queries = hooks.make_queries(scene);
        res.replay = replay_strokes(scene, strokes, job.replay, *queries);

        stage.begin("save");
        if (hooks.before_save) hooks.before_save(scene, strokes, res.replay);
        GltfExportOptions save;
        save.protect = inputs;
        save_gltf(scene, job.output, save);
        res.outputs = written_files(job.output);

        if (job.bake.size > 0) {
            stage.begin("bake");
            bake_edited(scene, job, inputs, &res);
        }
        stage.end();
    } catch (const Error &e) {
        stage.end();
        res.error = e.what();
        res.failed_in = stage.name();
    }
    return res;
}

}  // namespace microsculpt
