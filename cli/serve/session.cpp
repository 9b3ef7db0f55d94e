// cli/serve/session.cpp — strokes, views, undo/redo and saving (see session.h).
#include "serve/session.h"

#include <filesystem>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "edit/replay.h"
#include "edit/stroke.h"
#include "gltf/gltf_export.h"
#include "tracer/prepared_scene.h"
#include "util/error.h"
#include "util/overwrite_guard.h"

namespace microsculpt::serve {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

json vec_json(const Vec3f &v) { return json::array({v.x, v.y, v.z}); }

/// Hands the heap's free pages back to the system after an edit. A stroke allocates and
/// frees large buffers on several threads and glibc keeps the freed pages of each thread's
/// arena: without this, 120 small strokes on a 1024² texture field peaked at 449 MiB
/// instead of 391 (scripts/bench_serve_memory.py).
void release_free_memory() {
#if defined(__GLIBC__)
    malloc_trim(0);
#endif
}

bool is_curve(const json &stroke) {
    return stroke.value("tool", std::string()) == to_string(Tool::Curve);
}

/// Stroke k of `replay` as serve's report JSON.
json report_json(const ReplayResult &replay, size_t k) {
    const StrokeReport &r = replay.reports.at(k);
    json rep{{"summary", replay.summaries.at(k)}};
    visit_report_fields(r, [&](const char *key, const auto &value) { rep[key] = value; });
    if (r.uses_light) {
        const std::string &light = replay.light_descriptions.at(k);
        rep["light_index"] = r.light;
        rep["light"] = light.empty() ? "none" : light;
    }
    return rep;
}

}  // namespace

Session::Session(Scene scene, const json &camera, const SessionOptions &opts)
    : m_scene(std::move(scene)), m_opts(opts) {
    m_views.push_back({"view0", camera, resolve_camera(camera)});
    const Bounds3f bounds = m_scene.bounds();
    if (!bounds.empty()) {
        m_center = 0.5f * (bounds.min + bounds.max);
        m_radius = std::max(0.5f * glm::length(bounds.diagonal()), 1e-6f);
    }
    m_prepared = std::make_unique<PreparedScene>(m_scene, opts.threads);
    BrushOptions bo;
    bo.threads = opts.threads;
    m_engine = std::make_unique<BrushEngine>(m_scene, *m_prepared, bo);
    m_history = std::make_unique<FieldHistory>(m_scene, opts.snapshot_budget_bytes);
    m_hash = field_hash(m_scene);
    m_renderer =
        std::make_unique<ProgressiveRenderer>(*m_prepared, m_views[0].resolved, opts.render);
}

Session::~Session() = default;

json Session::view_json(const View &v, const json &strokes) const {
    return json{{"name", v.name},
                {"camera", v.camera},
                {"width", m_opts.render.width},
                {"height", m_opts.render.height},
                {"strokes", strokes}};
}

Camera Session::resolve_camera(const json &camera) const {
    View probe{"view", camera, Camera()};
    json file{{"microsculpt_strokes", 1},
              {"views", json::array({view_json(probe, json::array())})}};
    StrokeFile f = parse_strokes(file.dump(), "camera");
    resolve_strokes(&f, m_scene);
    f.views[0].camera.validate("camera");
    return f.views[0].camera;
}

StrokeFile Session::one_stroke_file(int view, const json &stroke) const {
    json file{{"microsculpt_strokes", 1},
              {"views", json::array({view_json(m_views[size_t(view)], json::array({stroke}))})}};
    StrokeFile f = parse_strokes(file.dump(), "stroke", m_opts.out_dir);
    resolve_strokes(&f, m_scene);
    return f;
}

bool Session::joins_previous(size_t i) const {
    return i > 0 && is_curve(m_strokes[i].stroke) && is_curve(m_strokes[i - 1].stroke);
}

size_t Session::solve_start(size_t i) const {
    while (joins_previous(i)) --i;
    return i;
}

void Session::solve_locked(size_t i) {
    const size_t first = solve_start(i);
    StrokeFile f = parse_strokes(stroke_document(first, i + 1).dump(), "stroke", m_opts.out_dir);
    resolve_strokes(&f, m_scene);
    ReplayResult replay = replay_strokes(m_scene, *m_engine, f);
    std::vector<json> reports;
    for (size_t k = 0; k <= i - first; ++k) reports.push_back(report_json(replay, k));
    m_strokes[i].reports = std::move(reports);
}

void Session::restore_to(size_t k) {
    // The states to rebuild, newest first: the field after stroke i is solved from the
    // field after solve_start(i) strokes. State 0 is always kept.
    std::vector<size_t> missing;
    size_t j = k;
    while (!m_history->has(j)) {
        missing.push_back(j);
        j = solve_start(j - 1);
    }
    m_history->restore(j, m_scene);
    for (auto it = missing.rbegin(); it != missing.rend(); ++it) {
        solve_locked(*it - 1);
        m_history->capture(*it, m_scene);
    }
}

void Session::leave_before_locked() {
    if (!m_before) return;
    restore_to(m_applied);
    m_before = false;
}

json Session::add_stroke(const json &stroke) {
    std::lock_guard<std::mutex> lock(m_mutex);
    if (!stroke.is_object()) throw Error("stroke: must be a JSON object (a §5 stroke)");
    if (stroke.contains("mask"))
        throw Error(
            "stroke: \"mask\" is not accepted by serve (it would read a file); "
            "paint with points");
    // Validate before anything changes: a bad stroke leaves the session as it was.
    one_stroke_file(m_view, stroke);
    m_renderer->edit(
        [&] {
            leave_before_locked();
            // The redo stack is dropped only once the stroke has been applied.
            std::vector<Applied> redo(m_strokes.begin() + long(m_applied), m_strokes.end());
            m_strokes.resize(m_applied);
            m_strokes.push_back({m_view, stroke, {}});
            try {
                const size_t first = solve_start(m_applied);
                if (first < m_applied) restore_to(first);  // a curve run: solved again, whole
                solve_locked(m_applied);
            } catch (...) {
                m_strokes.pop_back();
                m_strokes.insert(m_strokes.end(), redo.begin(), redo.end());
                restore_to(m_applied);
                throw;
            }
            m_history->drop_after(m_applied);
            ++m_applied;
            m_history->capture(m_applied, m_scene);
            m_hash = field_hash(m_scene);
            ++m_strokes_serial;
        },
        nullptr, true);
    release_free_memory();
    const std::vector<json> &reports = m_strokes[m_applied - 1].reports;
    json out = reports.back();
    if (reports.size() > 1) out["solved_with"] = reports.size() - 1;  // earlier curves
    out["generation"] = m_renderer->generation();
    out["field_hash"] = m_hash;
    out["strokes_serial"] = m_strokes_serial;
    return out;
}

bool Session::undo() {
    std::lock_guard<std::mutex> lock(m_mutex);
    if (m_applied == 0) return false;
    m_renderer->edit(
        [&] {
            m_before = false;  // restore_to puts the edited field back
            --m_applied;
            restore_to(m_applied);
            m_hash = field_hash(m_scene);
            ++m_strokes_serial;
        },
        nullptr, true);
    release_free_memory();
    return true;
}

bool Session::redo() {
    std::lock_guard<std::mutex> lock(m_mutex);
    if (m_applied >= m_strokes.size()) return false;
    m_renderer->edit(
        [&] {
            m_before = false;  // restore_to puts the edited field back
            restore_to(m_applied + 1);
            ++m_applied;
            m_hash = field_hash(m_scene);
            ++m_strokes_serial;
        },
        nullptr, true);
    release_free_memory();
    return true;
}

void Session::set_view(const json &camera) {
    std::lock_guard<std::mutex> lock(m_mutex);
    Camera resolved = resolve_camera(camera);
    int index = -1;
    for (size_t i = 0; i < m_views.size(); ++i)
        if (m_views[i].camera == camera) index = int(i);
    if (index < 0) {
        // A view that has no strokes (applied or to redo) is moved, not kept: orbiting
        // does not pile up views.
        bool used = false;
        for (const Applied &a : m_strokes) used = used || a.view == m_view;
        if (!used) {
            m_views[size_t(m_view)].camera = camera;
            m_views[size_t(m_view)].resolved = resolved;
            index = m_view;
        } else {
            m_views.push_back({"view" + std::to_string(m_views.size()), camera, resolved});
            index = int(m_views.size()) - 1;
        }
    }
    m_view = index;
    m_renderer->edit(nullptr, &m_views[size_t(index)].resolved, false);
}

void Session::set_overlay(bool on) {
    std::lock_guard<std::mutex> lock(m_mutex);
    m_overlay = on;
    m_renderer->set_overlay(on);
}

void Session::set_exposure(float stops) {
    std::lock_guard<std::mutex> lock(m_mutex);
    m_renderer->set_exposure(stops);
}

void Session::set_display_view(const std::string &name) {
    std::lock_guard<std::mutex> lock(m_mutex);
    m_renderer->set_display_view(name);
}

void Session::set_before(bool on) {
    std::lock_guard<std::mutex> lock(m_mutex);
    if (on == m_before) return;
    m_renderer->edit(
        [&] {
            if (on) {
                m_history->restore(0, m_scene);
                m_before = true;
            } else {
                leave_before_locked();
            }
        },
        nullptr, true);
}

std::string Session::stroke_file_text() const {
    std::lock_guard<std::mutex> lock(m_mutex);
    return stroke_text("strokes.json");
}

std::string Session::stroke_text(const std::string &name) const {
    return format_strokes(parse_strokes(stroke_document(0, m_applied).dump(), name));
}

json Session::stroke_document(size_t first, size_t end) const {
    // Consecutive strokes of one view form one view entry; views are applied in order.
    json views = json::array();
    int last = -1;
    for (size_t i = first; i < end; ++i) {
        const Applied &a = m_strokes[i];
        if (a.view != last) {
            views.push_back(view_json(m_views[size_t(a.view)], json::array()));
            last = a.view;
        }
        views.back()["strokes"].push_back(a.stroke);
    }
    return json{{"microsculpt_strokes", 1}, {"views", views}};
}

json Session::save(const std::string &subdir) {
    std::lock_guard<std::mutex> lock(m_mutex);
    fs::path rel(subdir);
    if (rel.is_absolute()) throw Error("save: \"dir\" must be relative to the output folder");
    for (const fs::path &part : rel)
        if (part == "..") throw Error("save: \"dir\" must not contain '..'");
    const fs::path root = fs::weakly_canonical(m_opts.out_dir);
    fs::path dir = fs::weakly_canonical(root / rel);
    auto [end, _] = std::mismatch(root.begin(), root.end(), dir.begin(), dir.end());
    if (end != root.end()) throw Error("save: \"dir\" lies outside the output folder");
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (!fs::is_directory(dir)) throw Error("save: cannot create " + dir.string());
    if (m_applied == 0) throw Error("save: there are no strokes to save");
    if (m_before) m_renderer->edit([&] { leave_before_locked(); }, nullptr, true);

    const std::string gltf = (dir / "edited.gltf").string();
    const std::string strokes = (dir / "strokes.json").string();
    const std::string text = stroke_text(strokes);
    refuse_overwriting_inputs(strokes, m_scene.files);
    // The scene is only read here; the renderer reads it too, which is safe.
    GltfExportOptions save_options = m_opts.save;
    save_options.protect = m_scene.files;  // the scene's own files, when saved beside them
    save_gltf(m_scene, gltf, save_options);
    write_stroke_text(strokes, text);
    return json{
        {"strokes", strokes}, {"gltf", gltf}, {"dir", dir.string()}, {"field_hash", m_hash}};
}

uint64_t Session::generation() const { return m_renderer->generation(); }

std::shared_ptr<const PreviewFrame> Session::frame() const { return m_renderer->frame(); }

json Session::state(int64_t since) const {
    std::lock_guard<std::mutex> lock(m_mutex);
    json views = json::array();
    const Vec3f center = m_center;
    const Float radius = m_radius;
    for (const View &v : m_views) {
        // The look-at the page orbits about: a look-at camera's own, else (a glTF camera
        // has no target) the camera with its target at the depth of the scene's centre.
        Vec3f right, up, forward;
        v.resolved.basis(&right, &up, &forward);
        Float depth = glm::dot(center - v.resolved.eye, forward);
        if (!(depth > 1e-3f * radius)) depth = std::max(radius, 1e-3f);
        views.push_back({{"name", v.name},
                         {"camera", v.camera},
                         {"lookat",
                          {{"eye", vec_json(v.resolved.eye)},
                           {"target", vec_json(v.resolved.eye + forward * depth)},
                           {"up", vec_json(up)},
                           {"yfov_deg", degrees(v.resolved.yfov)}}}});
        if (v.camera.is_object())
            for (auto it = v.camera.begin(); it != v.camera.end(); ++it)
                views.back()["lookat"][it.key()] = it.value();
    }
    json st{{"width", m_opts.render.width},
            {"height", m_opts.render.height},
            {"views", views},
            {"view", m_view},
            {"applied", m_applied},
            {"strokes_serial", m_strokes_serial},
            {"redo", m_strokes.size() - m_applied},
            {"environment", bool(m_scene.environment)},
            {"field_hash", m_hash},
            {"overlay", m_overlay},
            {"before", m_before},
            {"exposure", m_renderer->exposure()},
            {"display_view", m_renderer->display_view()},
            {"display_views", m_renderer->display_views()},
            {"generation", m_renderer->generation()},
            {"schedule", m_renderer->schedule()},
            {"out_dir", m_opts.out_dir}};
    if (since < 0 || uint64_t(since) != m_strokes_serial) {
        // Each applied stroke with its report in the solve that made the current field:
        // a curve run's strokes take theirs from the run's last applied stroke.
        std::vector<size_t> run_end(m_applied);  // the last applied stroke of i's solve
        for (size_t i = m_applied; i-- > 0;)
            run_end[i] = i + 1 < m_applied && joins_previous(i + 1) ? run_end[i + 1] : i;
        json strokes = json::array();
        for (size_t i = 0; i < m_applied; ++i) {
            const std::vector<json> &reports = m_strokes[run_end[i]].reports;
            strokes.push_back({{"view", m_strokes[i].view},
                               {"stroke", m_strokes[i].stroke},
                               {"report", reports.at(reports.size() - 1 - (run_end[i] - i))}});
        }
        st["strokes"] = strokes;
    }
    if (since < 0) {
        // What never changes in a session: the full state only.
        json lights = json::array();
        for (size_t i = 0; i < m_scene.lights.size(); ++i)
            lights.push_back({{"index", i},
                              {"name", m_scene.lights[i].name.empty() ? "light " + std::to_string(i)
                                                                      : m_scene.lights[i].name}});
        st["lights"] = lights;
        // The tools, their keys and which take a light: edit/stroke.h's one table.
        json tools = json::array();
        for (Tool t : all_tools())
            tools.push_back({{"name", to_string(t)},
                             {"uses_light", tool_uses_light(t)},
                             {"keys", tool_keys(t)}});
        st["tools"] = tools;
        st["curve_defaults"] = {{"width", kCurveDefaultWidth},
                                {"radius_per_width", kCurveDefaultRadiusPerWidth}};
    }
    const ProgressiveRenderer::Activity activity = m_renderer->activity();
    st["rendering_spp"] = activity.rendering_spp;
    st["passes_cancelled"] = activity.passes_cancelled;
    if (auto f = m_renderer->frame())
        st["frame"] = {{"serial", f->serial},
                       {"spp", f->spp},
                       {"generation", f->generation},
                       {"ms_after_edit", f->ms_after_edit},
                       {"pass_ms", f->pass_ms}};
    return st;
}

}  // namespace microsculpt::serve
