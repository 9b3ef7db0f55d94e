// bindings/py_strokes.cpp — microsculpt.apply_strokes() and run_asset_job() (edit/replay.h,
// gltf/asset_job.h, with Embree queries from tracer/prepared_scene.h). apply_strokes replays a
// stroke file, or the same document given as a Python dict, on a scene's direction field
// and returns what each stroke did; the replay runs on a copy of the scene without the
// GIL, and only when every stroke succeeded are the edited meshes moved back, so a bad
// stroke leaves the scene unchanged. run_asset_job is one asset through sculpt and bake
// (the task of python -m microsculpt.batch).
#include "edit/replay.h"
#include "edit/stroke.h"
#include "gltf/asset_job.h"
#include "gltf/gltf_import.h"
#include "py_common.h"
#include "scene/lights.h"
#include "tracer/prepared_scene.h"
#include "util/error.h"
#include "util/limits.h"

namespace microsculpt::python {

namespace {

/// json.dumps of a stroke document, numpy values included (as lists and numbers).
std::string dict_to_json(py::handle doc) {
    py::object json = py::module_::import("json");
    py::cpp_function to_plain([](py::handle o) -> py::object {
        if (py::hasattr(o, "tolist")) return o.attr("tolist")();
        throw py::type_error("apply_strokes: " + py::repr(o).cast<std::string>() +
                             " is not JSON data");
    });
    try {
        return json.attr("dumps")(doc, py::arg("default") = to_plain, py::arg("allow_nan") = false)
            .cast<std::string>();
    } catch (py::error_already_set &e) {
        if (e.matches(PyExc_ValueError) || e.matches(PyExc_TypeError))
            throw py::value_error("apply_strokes: the stroke dict is not valid JSON data (" +
                                  std::string(py::str(e.value())) + ")");
        throw;
    }
}

py::object or_none(int v) { return v < 0 ? py::object(py::none()) : py::object(py::int_(v)); }

py::object str_or_none(const std::string &s) {
    return s.empty() ? py::object(py::none()) : py::object(py::str(s));
}

/// What stroke i of a replay did, as a dict (apply_strokes' and run_asset_job's "strokes").
py::dict report_dict(const ReplayResult &r, size_t i) {
    const StrokeReport &s = r.reports[i];
    py::dict d;
    d["view"] = s.view;
    d["stroke"] = s.stroke;
    d["view_name"] = s.view_name;
    d["uses_light"] = s.uses_light;
    d["light_kind"] =
        s.uses_light ? py::object(py::str(to_string(s.light_kind))) : py::object(py::none());
    d["light"] = or_none(s.light);
    d["light_description"] = str_or_none(r.light_descriptions[i]);
    const bool chose = s.uses_light && is_chosen(s.light_kind);
    d["score"] = chose ? py::object(py::float_(s.choice.score)) : py::object(py::none());
    d["runner_up"] = chose ? or_none(s.choice.runner_up) : py::object(py::none());
    d["runner_up_score"] = chose && s.choice.runner_up >= 0
                               ? py::object(py::float_(s.choice.runner_up_score))
                               : py::object(py::none());
    d["scores"] = chose ? py::cast(s.choice.scores) : py::cast(std::vector<double>());
    d["light_switches"] = s.light_switches;
    visit_report_fields(s, [&](const char *key, const auto &value) { d[key] = value; });
    d["summary"] = r.summaries[i];
    return d;
}

py::list report_dicts(const ReplayResult &r) {
    py::list list;
    for (size_t i = 0; i < r.reports.size(); ++i) list.append(report_dict(r, i));
    return list;
}

/// The `threads`, `field` and `field_size` arguments (`who` starts the messages).
ReplayOptions replay_options(int threads, py::handle field, py::handle field_size,
                             const std::string &who) {
    if (threads < 0 || threads > kMaxThreads)
        throw py::value_error(who + ": threads must be in 0.." + std::to_string(kMaxThreads));
    ReplayOptions o;
    o.brush.threads = threads;
    if (!field.is_none()) {
        if (!py::isinstance<py::str>(field))
            throw py::type_error(who + ": field must be 'vertex', 'texture' or None");
        std::string kind = field.cast<std::string>();
        if (kind != "vertex" && kind != "texture")
            throw py::value_error(who + ": field must be 'vertex', 'texture' or None, got '" +
                                  kind + "'");
        o.field.mode = kind == "vertex" ? FieldChoice::Mode::Vertex : FieldChoice::Mode::Texture;
    }
    if (!field_size.is_none()) {
        if (o.field.mode != FieldChoice::Mode::Texture)
            throw py::value_error(who + ": field_size needs field='texture'");
        int size = field_size.cast<int>();
        if (size < 1 || size > kMaxFieldSize)
            throw py::value_error(who + ": field_size must be in 1.." +
                                  std::to_string(kMaxFieldSize));
        o.field.size = size;
    }
    return o;
}

}  // namespace

void declare_strokes(py::module_ &m) {
    m.def(
        "apply_strokes",
        [](const std::shared_ptr<Scene> &scene, py::object strokes, int threads,
           py::object base_dir, py::object field, py::object field_size) {
            ReplayOptions opts = replay_options(threads, field, field_size, "apply_strokes");
            StrokeFile file;
            if (py::isinstance<py::dict>(strokes)) {
                std::string text = dict_to_json(strokes);
                std::string dir =
                    base_dir.is_none() ? "" : path_string(base_dir, "apply_strokes: base_dir");
                file = without_gil([&] { return parse_strokes(text, "strokes", dir); });
            } else if (py::isinstance<py::str>(strokes) || py::hasattr(strokes, "__fspath__")) {
                if (!base_dir.is_none())
                    throw py::value_error(
                        "apply_strokes: base_dir is only for stroke dicts "
                        "(a file's masks are relative to its folder)");
                std::string path = path_string(strokes, "apply_strokes: strokes");
                file = without_gil([&] { return load_strokes(path); });
            } else {
                throw py::type_error(
                    "apply_strokes: strokes must be a stroke-file path or a "
                    "dict in the microsculpt_strokes format, got " +
                    std::string(Py_TYPE(strokes.ptr())->tp_name));
            }
            // The replay edits a copy made and moved back with the GIL held: a bad stroke
            // leaves the scene unchanged, and Python never sees a half-edited scene.
            Scene copy = *scene;
            ReplayResult r = without_gil([&] {
                PreparedScene queries(copy, threads);
                return replay_strokes(copy, file, opts, queries);
            });
            // Success: move the edited meshes back in place (Mesh handles stay valid).
            for (size_t i = 0; i < scene->meshes.size() && i < copy.meshes.size(); ++i)
                scene->meshes[i] = std::move(copy.meshes[i]);

            py::dict report;
            report["strokes"] = report_dicts(r);
            report["candidates"] = r.candidate_descriptions;
            report["seconds"] = r.seconds;
            return report;
        },
        py::arg("scene"), py::arg("strokes"), py::arg("threads") = 0,
        py::arg("base_dir") = py::none(), py::arg("field") = py::none(),
        py::arg("field_size") = py::none(),
        "Replays strokes — a microsculpt_strokes file path, or the same document as a dict "
        "(mask paths relative to base_dir) — on the scene's direction field, in place. "
        "Returns {'strokes': [per-stroke dicts: tool, stamps, vertices_touched, light_kind "
        "('index', 'direction', 'auto', 'auto_each' or 'brightest'), light, score, "
        "runner_up, scores, summary, ...], 'candidates': [light descriptions], 'seconds'}. "
        "A bad stroke raises microsculpt.Error (naming the JSON path) and leaves the scene "
        "unchanged. field: where each mesh's field lives — None (a texture for meshes with "
        "non-overlapping UVs, of their KHR texture's size or field_size or 1024; else the "
        "vertices), 'vertex' or 'texture' (like sculpt --field).");

    m.def(
        "run_asset_job",
        [](py::object scene, py::object output, py::object strokes, py::object environment,
           std::vector<std::string> lights, int threads, py::object field, py::object field_size,
           int bake_size, const std::string &encoding, bool udim, const std::string &bake_format) {
            AssetJob job;
            job.replay = replay_options(threads, field, field_size, "run_asset_job");
            job.scene_path = path_string(scene, "run_asset_job: scene");
            job.output = path_string(output, "run_asset_job: output");
            job.strokes_path = path_string(strokes, "run_asset_job: strokes");
            job.bake.size = bake_size;
            job.bake.encoding = parse_tangent_encoding(encoding);
            job.bake.udim = udim;
            job.bake.extension = "." + bake_format;
            std::shared_ptr<EnvironmentMap> env;
            if (!environment.is_none()) env = environment.cast<std::shared_ptr<EnvironmentMap>>();

            AssetJobHooks hooks;
            hooks.load = [&] {
                std::vector<Light> extra;  // the cheap specs first, as `sculpt --light`
                for (const std::string &spec : lights) extra.push_back(parse_light_spec(spec));
                Scene s = load_gltf(job.scene_path);
                s.environment = env;
                for (Light &l : extra) s.lights.push_back(std::move(l));
                return s;
            };
            hooks.make_queries = [threads](const Scene &s) {
                return std::make_unique<PreparedScene>(s, threads);
            };
            AssetJobResult r = without_gil([&] { return run_asset_job(job, hooks); });

            py::dict out;
            out["error"] = str_or_none(r.error);
            out["failed_in"] = str_or_none(r.failed_in);
            py::dict seconds;
            for (const auto &[stage, secs] : r.seconds) seconds[py::str(stage)] = secs;
            out["seconds"] = seconds;
            out["strokes"] = report_dicts(r.replay);
            out["candidates"] = r.replay.candidate_descriptions;
            out["outputs"] = r.outputs;
            py::list baked, not_baked;
            for (const BakedMesh &b : r.baked) {
                py::dict d;
                d["mesh"] = b.mesh;
                d["path"] = b.path;
                baked.append(d);
            }
            for (const UnbakedMesh &b : r.not_baked) {
                py::dict d;
                d["mesh"] = b.mesh;
                d["reason"] = b.reason;
                not_baked.append(d);
            }
            out["baked"] = baked;
            out["not_baked"] = not_baked;
            return out;
        },
        py::arg("scene"), py::arg("output"), py::arg("strokes"),
        py::arg("environment") = py::none(), py::arg("lights") = std::vector<std::string>(),
        py::arg("threads") = 0, py::arg("field") = py::none(), py::arg("field_size") = py::none(),
        py::arg("bake_size") = AssetBakeOptions().size, py::arg("encoding") = "khr",
        py::arg("udim") = false, py::arg("bake_format") = "png",
        "One asset through sculpt and bake, as `microsculpt sculpt SCENE --strokes STROKES -o "
        "OUTPUT` and then, with bake_size > 0, `microsculpt bake OUTPUT --mesh MESH --size "
        "BAKE_SIZE --encoding ENCODING [--udim] -o <OUTPUT stem>.<mesh label>.tangent.<png|exr>` "
        "for every mesh the strokes edited write them (byte for byte the same files): "
        "the task of python -m microsculpt.batch. environment: an Environment; lights: --light "
        "SPECs; field, field_size: as apply_strokes. A bad input does not raise: it ends the "
        "job, and the result says why and where. Returns {'error': message or None, "
        "'failed_in': 'load', 'strokes', 'save', 'bake' or None, 'seconds': {stage: "
        "seconds}, 'strokes': [apply_strokes' per-stroke dicts], 'candidates', 'outputs': "
        "[files written, relative to OUTPUT's folder], 'baked': [{'mesh', 'path'}], "
        "'not_baked': [{'mesh', 'reason'}]}.");
}

}  // namespace microsculpt::python
