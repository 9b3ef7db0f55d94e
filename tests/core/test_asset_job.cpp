// tests/core/test_asset_job.cpp — one asset through sculpt and bake (gltf/asset_job.h) with
// fake ray queries: two planes side by side (one with UVs, one without) combed across, the
// edited scene written with the files it names, the mesh with UVs baked and the other
// listed as not baked; the stage an error stops in and that nothing is written then; an
// output that is an input; exceptions that are not bad input propagate; the bake file
// labels.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <glm/gtc/matrix_transform.hpp>

#include "edit_fixtures.h"
#include "gltf/asset_job.h"
#include "gltf/gltf_export.h"
#include "gltf/gltf_import.h"
#include "scene/procedural.h"
#include "stats/test_support.h"
#include "util/error.h"
#include "util/image_io.h"

namespace microsculpt {
namespace {

namespace fs = std::filesystem;
using test::brushed_metal;
using test::NoOccluders;
using test::TempDir;

/// Planes "left" (UVs) and "right" (no UVs), side 2, at x = ∓1.1, facing +Y; saved as
/// glTF in `dir`. Returns the path.
std::string write_asset(const fs::path &dir) {
    Scene s;
    s.materials.push_back(brushed_metal());
    for (int i = 0; i < 2; ++i) {
        Mesh plane = make_plane(2.f, 8);
        plane.name = i == 0 ? "left" : "right";
        plane.material = 0;
        if (i == 1) plane.uv0.clear();
        s.meshes.push_back(plane);
        const Vec3f at(i == 0 ? -1.1f : 1.1f, 0.f, 0.f);
        s.instances.push_back(Instance{i, glm::translate(Mat4f(1.f), at), -1});
    }
    const std::string path = (dir / "asset.gltf").string();
    save_gltf(s, path);
    return path;
}

/// A comb across both planes, seen from above.
std::string write_strokes_file(const fs::path &dir, const std::string &stroke = "") {
    const std::string comb =
        R"({"tool": "comb", "radius": 6, "points": [[4, 24], [28, 30], [60, 24]]})";
    std::ofstream((dir / "strokes.json").string())
        << R"({"microsculpt_strokes": 1, "views": [{"name": "top", "camera": {"eye": [0, 5, 0],)"
           R"( "target": [0, 0, 0], "up": [0, 0, -1], "yfov_deg": 60}, "width": 64,)"
           R"( "height": 48, "strokes": [)"
        << (stroke.empty() ? comb : stroke) << "]}]}";
    return (dir / "strokes.json").string();
}

struct Fixture {
    TempDir in{"asset_in"}, out{"asset_out"};
    AssetJob job;
    AssetJobHooks hooks;
    Fixture() {
        job.scene_path = write_asset(in.path());
        job.strokes_path = write_strokes_file(in.path());
        job.output = out.file("edited.gltf");
        job.replay.field.mode = FieldChoice::Mode::Vertex;
        job.bake.size = 16;
        hooks.load = [this] { return load_gltf(job.scene_path); };
        hooks.make_queries = [](const Scene &) { return std::make_unique<NoOccluders>(); };
    }
    std::vector<std::string> written() const {
        std::vector<std::string> names;
        for (const auto &e : fs::directory_iterator(out.path()))
            names.push_back(e.path().filename().string());
        std::sort(names.begin(), names.end());
        return names;
    }
};

std::vector<std::string> stages(const AssetJobResult &r) {
    std::vector<std::string> out;
    for (const auto &s : r.seconds) out.push_back(s.first);
    return out;
}

TEST(AssetJob, SculptsSavesAndBakesTheEditedMeshes) {
    Fixture f;
    AssetJobResult r = run_asset_job(f.job, f.hooks);
    ASSERT_EQ(r.error, "");
    EXPECT_EQ(r.failed_in, "");
    EXPECT_EQ(stages(r), (std::vector<std::string>{"load", "strokes", "save", "bake"}));
    ASSERT_EQ(r.replay.reports.size(), 1u);
    EXPECT_EQ(r.replay.summaries[0].rfind("view 0 'top' stroke 0 comb: ", 0), 0u);

    // The outputs are exactly the files in the output folder.
    std::vector<std::string> outputs = r.outputs;
    std::sort(outputs.begin(), outputs.end());
    EXPECT_EQ(outputs, f.written());
    EXPECT_EQ(r.outputs.front(), "edited.gltf");
    EXPECT_NE(std::find(r.outputs.begin(), r.outputs.end(), "edited.bin"), r.outputs.end());

    // Both planes were combed; the one with UVs is baked, the other cannot be.
    const Scene edited = load_gltf(f.job.output);
    ASSERT_EQ(edited.meshes.size(), 2u);
    const std::string left = edited.meshes[0].name, right = edited.meshes[1].name;
    ASSERT_EQ(r.baked.size(), 1u);
    EXPECT_EQ(r.baked[0].mesh, left);
    EXPECT_EQ(r.baked[0].path, "edited." + mesh_file_label(edited, 0) + ".tangent.png");
    ASSERT_EQ(r.not_baked.size(), 1u);
    EXPECT_EQ(r.not_baked[0].mesh, right);
    EXPECT_EQ(r.not_baked[0].reason, "no TEXCOORD_0 (UVs)");
    Image map = read_image(f.out.file(r.baked[0].path));
    EXPECT_EQ(map.width(), 16);
    EXPECT_EQ(map.height(), 16);
}

TEST(AssetJob, ErrorsNameTheStageAndWriteNothing) {
    {
        // A bad stroke file: stage "load", before the scene is even read.
        Fixture f;
        write_strokes_file(f.in.path(), R"({"tool": "comb", "radius": -1, "points": [[1, 1]]})");
        bool loaded = false;
        f.hooks.load = [&] {
            loaded = true;
            return load_gltf(f.job.scene_path);
        };
        AssetJobResult r = run_asset_job(f.job, f.hooks);
        EXPECT_EQ(r.failed_in, "load");
        EXPECT_EQ(r.error, f.job.strokes_path + ": views[0].strokes[0].radius: must be > 0");
        EXPECT_FALSE(loaded);
        EXPECT_EQ(stages(r), std::vector<std::string>{"load"});
        EXPECT_TRUE(f.written().empty());
    }
    {
        // A light index the scene does not have: stage "strokes".
        Fixture f;
        write_strokes_file(f.in.path(), R"({"tool": "highlight", "light": 2, "points": [[1, 1]]})");
        AssetJobResult r = run_asset_job(f.job, f.hooks);
        EXPECT_EQ(r.failed_in, "strokes");
        EXPECT_NE(r.error.find("views[0].strokes[0].light: index 2 out of range"),
                  std::string::npos)
            << r.error;
        EXPECT_TRUE(f.written().empty());
    }
    {
        // before_save refuses (sculpt --render failing): stage "save", no glTF.
        Fixture f;
        f.hooks.before_save = [](const Scene &, const StrokeFile &s, const ReplayResult &rr) {
            EXPECT_TRUE(s.resolved);
            EXPECT_EQ(rr.reports.size(), 1u);
            throw Error("render.png: cannot render");
        };
        AssetJobResult r = run_asset_job(f.job, f.hooks);
        EXPECT_EQ(r.failed_in, "save");
        EXPECT_EQ(r.error, "render.png: cannot render");
        EXPECT_EQ(r.replay.reports.size(), 1u);
        EXPECT_TRUE(f.written().empty());
    }
    {
        // Bake options are checked first.
        Fixture f;
        f.job.bake.size = 40000;
        AssetJobResult r = run_asset_job(f.job, f.hooks);
        EXPECT_EQ(r.failed_in, "load");
        EXPECT_EQ(r.error.rfind("bake size 40000: must be in 1..32768", 0), 0u) << r.error;
        f.job.bake.size = 16;
        f.job.bake.extension = ".jpg";
        r = run_asset_job(f.job, f.hooks);
        EXPECT_NE(r.error.find("'.jpg'"), std::string::npos) << r.error;
        EXPECT_TRUE(f.written().empty());
    }
}

TEST(AssetJob, RefusesToOverwriteItsInputs) {
    Fixture f;
    const std::string env = f.in.file("studio.exr");
    std::ofstream(env) << "not read";
    for (const std::string &bad : {f.job.scene_path, f.job.strokes_path, env}) {
        AssetJob job = f.job;
        job.inputs = {env};
        job.output = bad;
        AssetJobResult r = run_asset_job(job, f.hooks);
        EXPECT_EQ(r.failed_in, "load");
        EXPECT_NE(r.error.find(bad + ": the output is an input of this command"), std::string::npos)
            << r.error;
        job.output = f.out.file("edited.gltf");
        job.other_outputs = {bad};
        r = run_asset_job(job, f.hooks);
        EXPECT_NE(r.error.find("the output is an input"), std::string::npos) << r.error;
    }
    EXPECT_TRUE(f.written().empty());
}

TEST(AssetJob, FaultsThatAreNotBadInputPropagate) {
    Fixture f;
    f.hooks.make_queries = [](const Scene &) -> std::unique_ptr<SceneQueries> {
        throw std::runtime_error("no device");
    };
    EXPECT_THROW(run_asset_job(f.job, f.hooks), std::runtime_error);
    EXPECT_TRUE(f.written().empty());
}

TEST(AssetJob, MeshFileLabels) {
    Scene s;
    for (const char *name : {"sphere/0", "a b:c", "\xc3\xa9t\xc3\xa9/1", "x/0", "x_0", "ok.-_9"}) {
        Mesh m;
        m.name = name;
        s.meshes.push_back(m);
    }
    EXPECT_EQ(mesh_file_label(s, 0), "sphere_0");
    EXPECT_EQ(mesh_file_label(s, 1), "a_b_c");
    EXPECT_EQ(mesh_file_label(s, 2), "_t__1");  // one '_' per character, not per byte
    EXPECT_EQ(mesh_file_label(s, 3), "x_0.3");  // shared labels get the mesh index
    EXPECT_EQ(mesh_file_label(s, 4), "x_0.4");
    EXPECT_EQ(mesh_file_label(s, 5), "ok.-_9");
}

}  // namespace
}  // namespace microsculpt
