// core/edit/src/stroke.cpp — the `microsculpt_strokes` v1 reader (nlohmann::json) with strict
// validation: every value is checked for type, finiteness and range, unknown keys and keys
// that do not apply to a tool are refused, masks are loaded and their size checked, and
// every message names the file and the JSON path of the bad value; each stroke and camera
// keeps its JSON (the writer, stroke_writer.cpp, writes it back). Also the scene-level
// checks (camera names, light indices) and the stamp layout along a stroke's polyline.
#include "edit/stroke.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>

#include <nlohmann/json.hpp>

#include "scene/scene.h"
#include "util/error.h"
#include "util/image_io.h"
#include "util/limits.h"

namespace microsculpt {

const char *to_string(Tool t) {
    switch (t) {
    case Tool::Highlight: return "highlight";
    case Tool::AlignAll: return "align_all";
    case Tool::Suppress: return "suppress";
    case Tool::Comb: return "comb";
    case Tool::Smooth: return "smooth";
    case Tool::Erase: return "erase";
    case Tool::Strength: return "strength";
    case Tool::Curve: return "curve";
    }
    return "unknown";
}

const std::vector<Tool> &all_tools() {
    static const std::vector<Tool> tools = {Tool::Highlight, Tool::AlignAll, Tool::Suppress,
                                            Tool::Comb,      Tool::Smooth,   Tool::Erase,
                                            Tool::Strength,  Tool::Curve};
    return tools;
}

bool tool_uses_light(Tool t) {
    return t == Tool::Highlight || t == Tool::Suppress || t == Tool::AlignAll || t == Tool::Curve;
}

const std::vector<std::string> &tool_keys(Tool t) {
    static const std::vector<std::string> stamped_light = {
        "light", "radius", "hardness", "strength", "spacing", "points", "mask"};
    static const std::vector<std::string> stamped = {"radius",  "hardness", "strength",
                                                     "spacing", "points",   "mask"};
    static const std::vector<std::string> align_all = {"light", "strength"};
    static const std::vector<std::string> comb = {"radius", "hardness", "strength", "spacing",
                                                  "points"};
    static const std::vector<std::string> strength = {"radius", "hardness", "strength", "spacing",
                                                      "points", "mask",     "value"};
    static const std::vector<std::string> curve = {"light", "width", "radius", "points"};
    switch (t) {
    case Tool::Highlight:
    case Tool::Suppress: return stamped_light;
    case Tool::AlignAll: return align_all;
    case Tool::Comb: return comb;
    case Tool::Smooth:
    case Tool::Erase: return stamped;
    case Tool::Strength: return strength;
    case Tool::Curve: return curve;
    }
    return stamped;
}

const char *to_string(StrokeLight::Kind k) {
    switch (k) {
    case StrokeLight::Kind::Index: return "index";
    case StrokeLight::Kind::Direction: return "direction";
    case StrokeLight::Kind::Auto: return "auto";
    case StrokeLight::Kind::AutoEach: return "auto_each";
    case StrokeLight::Kind::Brightest: return "brightest";
    }
    return "unknown";
}

bool is_chosen(StrokeLight::Kind k) {
    return k == StrokeLight::Kind::Auto || k == StrokeLight::Kind::AutoEach ||
           k == StrokeLight::Kind::Brightest;
}

Float brush_falloff(Float x, Float hardness) {
    if (!(x < 1.f)) return 0.f;
    if (x <= hardness) return 1.f;
    Float t = (x - hardness) / (1.f - hardness);
    return 1.f - t * t * (3.f - 2.f * t);
}

namespace {

using nlohmann::json;

constexpr int kMaxStampsPerStroke = 1000000;
// Input budgets: a stroke recorded at 240 Hz for seven minutes has 100 000 points; a file
// of 64 MiB holds several million. Anything larger is refused before it is parsed.
constexpr size_t kMaxPointsPerStroke = 100000;
constexpr size_t kMaxPointsPerFile = 2000000;
constexpr std::uintmax_t kMaxStrokeFileBytes = 64u << 20;

/// Error reporting with the file name and a JSON path.
class Reader {
  public:
    Reader(std::string file, std::string base_dir)
        : m_file(std::move(file)), m_base_dir(std::move(base_dir)) {}

    [[noreturn]] void fail(const std::string &path, const std::string &msg) const {
        throw Error(m_file + ": " + path + ": " + msg);
    }
    const std::string &file() const { return m_file; }
    const std::string &base_dir() const { return m_base_dir; }

    static std::string member(const std::string &path, const std::string &key) {
        return path.empty() ? key : path + "." + key;
    }
    static std::string element(const std::string &path, size_t i) {
        return path + "[" + std::to_string(i) + "]";
    }

    void require_object(const json &j, const std::string &path) const {
        if (!j.is_object()) fail(path, "must be an object, got " + type_name(j));
    }
    /// Every key of j must be in `known`.
    void check_keys(const json &j, const std::string &path,
                    std::initializer_list<const char *> known) const {
        for (auto it = j.begin(); it != j.end(); ++it) {
            bool ok = false;
            for (const char *k : known) ok = ok || it.key() == k;
            if (!ok) {
                std::string list;
                for (const char *k : known) list += (list.empty() ? "" : ", ") + std::string(k);
                fail(member(path, it.key()), "unknown key (expected one of " + list + ")");
            }
        }
    }
    double number(const json &j, const std::string &path) const {
        if (!j.is_number()) fail(path, "must be a number, got " + type_name(j));
        double v = j.get<double>();
        if (!std::isfinite(v)) fail(path, "must be finite");
        return v;
    }
    /// A number in [lo, hi] (open at lo when lo_open).
    Float number_in(const json &j, const std::string &path, double lo, double hi,
                    bool lo_open = false) const {
        double v = number(j, path);
        if (lo_open && !(v > lo)) fail(path, "must be > " + fmt(lo));
        if (!lo_open && v < lo) fail(path, "must be >= " + fmt(lo));
        if (v > hi) fail(path, "must be <= " + fmt(hi));
        return Float(v);
    }
    int integer(const json &j, const std::string &path, int lo, int hi) const {
        if (!j.is_number_integer())
            fail(path,
                 "must be an integer, got " + type_name(j) + (j.is_number() ? " " + j.dump() : ""));
        long long v = j.get<long long>();
        if (v < lo || v > hi)
            fail(path, "must be in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " +
                           std::to_string(v));
        return int(v);
    }
    std::string string(const json &j, const std::string &path) const {
        if (!j.is_string()) fail(path, "must be a string, got " + type_name(j));
        return j.get<std::string>();
    }
    Vec3f vec3(const json &j, const std::string &path) const {
        if (!j.is_array() || j.size() != 3)
            fail(path, "must be an array of 3 numbers, got " + describe(j));
        Vec3f v;
        for (size_t i = 0; i < 3; ++i) v[int(i)] = Float(number(j[i], element(path, i)));
        return v;
    }

    static std::string type_name(const json &j) {
        switch (j.type()) {
        case json::value_t::null: return "null";
        case json::value_t::object: return "an object";
        case json::value_t::array: return "an array";
        case json::value_t::string: return "a string";
        case json::value_t::boolean: return "a boolean";
        case json::value_t::number_integer:
        case json::value_t::number_unsigned:
        case json::value_t::number_float: return "a number";
        default: return "an unsupported value";
        }
    }
    static std::string describe(const json &j) {
        if (j.is_array()) return "an array of " + std::to_string(j.size());
        return type_name(j);
    }
    static std::string fmt(double v) {
        std::ostringstream s;
        s << v;
        return s.str();
    }

  private:
    std::string m_file, m_base_dir;
};

Tool parse_tool(const Reader &r, const json &j, const std::string &path) {
    std::string s = r.string(j, path);
    std::string names;
    for (Tool t : all_tools()) {
        if (s == to_string(t)) return t;
        names += (names.empty()      ? ""
                  : t == Tool::Curve ? " or "
                                     : ", ") +
                 std::string(to_string(t));
    }
    r.fail(path, "unknown tool '" + s + "' (expected " + names + ")");
}

StrokeLight parse_light(const Reader &r, const json &j, const std::string &path) {
    StrokeLight l;
    const char *expected =
        "must be a light index, {\"direction\": [x, y, z]}, \"auto\", "
        "\"auto_each\" or \"brightest\"";
    if (j.is_string()) {
        std::string s = j.get<std::string>();
        if (s == "auto")
            l.kind = StrokeLight::Kind::Auto;
        else if (s == "auto_each")
            l.kind = StrokeLight::Kind::AutoEach;
        else if (s == "brightest")
            l.kind = StrokeLight::Kind::Brightest;
        else
            r.fail(path, std::string(expected) + ", got \"" + s + "\"");
    } else if (j.is_number()) {
        l.kind = StrokeLight::Kind::Index;
        l.index = r.integer(j, path, 0, 1 << 30);
    } else if (j.is_object()) {
        r.check_keys(j, path, {"direction"});
        if (!j.contains("direction")) r.fail(path, "missing \"direction\"");
        Vec3f d = r.vec3(j["direction"], Reader::member(path, "direction"));
        if (!(glm::dot(d, d) > 0)) r.fail(Reader::member(path, "direction"), "must not be zero");
        l.kind = StrokeLight::Kind::Direction;
        l.direction = glm::normalize(d);
    } else {
        r.fail(path, std::string(expected) + ", got " + Reader::type_name(j));
    }
    return l;
}

Camera parse_camera(const Reader &r, const json &j, const std::string &path) {
    r.check_keys(j, path, {"eye", "target", "up", "yfov_deg"});
    for (const char *k : {"eye", "target"})
        if (!j.contains(k)) r.fail(path, std::string("missing \"") + k + "\"");
    Vec3f eye = r.vec3(j["eye"], Reader::member(path, "eye"));
    Vec3f target = r.vec3(j["target"], Reader::member(path, "target"));
    Vec3f up(0, 1, 0);
    if (j.contains("up")) up = r.vec3(j["up"], Reader::member(path, "up"));
    Float fov = 40.f;
    if (j.contains("yfov_deg"))
        fov = r.number_in(j["yfov_deg"], Reader::member(path, "yfov_deg"), 0, 179.9, true);
    Vec3f f = target - eye;
    if (!(glm::dot(f, f) > 0)) r.fail(Reader::member(path, "target"), "equals the eye");
    // The camera's own checks (range first) before the up test: an eye at 3e38 makes
    // target − eye overflow, which the up test would blame on the up vector.
    Camera camera = Camera::look_at(eye, target, up, radians(fov));
    if (glm::dot(up, up) > 0)
        if (const std::string why = camera.problem(); !why.empty()) r.fail(path, why);
    Vec3f side = glm::cross(glm::normalize(f), up);
    if (!(glm::dot(side, side) > 1e-10f))
        r.fail(Reader::member(path, "up"), "must not be zero or parallel to target − eye");
    return camera;
}

/// Reads a mask image as one channel in [0, 1] and checks its size.
Image load_mask(const Reader &r, const std::string &file, const std::string &path, int width,
                int height) {
    std::filesystem::path p(file);
    if (p.is_relative() && !r.base_dir().empty()) p = std::filesystem::path(r.base_dir()) / p;
    Image img;
    try {
        img = read_image(p.string());
    } catch (const Error &e) {
        r.fail(path, e.what());
    }
    if (img.width() != width || img.height() != height)
        r.fail(path, p.string() + " is " + std::to_string(img.width()) + "x" +
                         std::to_string(img.height()) + " but the view is " +
                         std::to_string(width) + "x" + std::to_string(height));
    Image mask(width, height, 1);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            Float v = img.channels() >= 3 ? luminance(img.rgb(x, y)) : img.at(x, y, 0);
            mask.at(x, y, 0) = std::clamp(v, 0.f, 1.f);
        }
    return mask;
}

Stroke parse_stroke(const Reader &r, const json &j, const std::string &path, int width,
                    int height) {
    r.require_object(j, path);
    r.check_keys(j, path,
                 {"tool", "light", "radius", "hardness", "strength", "spacing", "points", "mask",
                  "value", "width"});
    if (!j.contains("tool")) r.fail(path, "missing \"tool\"");
    Stroke s;
    s.where = r.file() + ": " + path;
    s.source = j.dump();
    s.tool = parse_tool(r, j["tool"], Reader::member(path, "tool"));
    const std::string tool = to_string(s.tool);
    // Keys that exist but do not apply to this tool (tool_keys is the one table).
    const std::vector<std::string> &keys = tool_keys(s.tool);
    for (auto it = j.begin(); it != j.end(); ++it)
        if (it.key() != "tool" && std::find(keys.begin(), keys.end(), it.key()) == keys.end())
            r.fail(Reader::member(path, it.key()), "does not apply to tool '" + tool + "'");

    if (j.contains("light")) s.light = parse_light(r, j["light"], Reader::member(path, "light"));
    if (j.contains("strength"))
        s.strength = r.number_in(j["strength"], Reader::member(path, "strength"), 0, 1);
    if (j.contains("value"))
        s.value = r.number_in(j["value"], Reader::member(path, "value"), 0, 1e6);
    else if (s.tool == Tool::Strength)
        r.fail(path, "missing \"value\" (the strength tool's target)");

    if (s.tool == Tool::AlignAll) return s;

    if (s.tool == Tool::Curve) {
        if (j.contains("width"))
            s.width = r.number_in(j["width"], Reader::member(path, "width"), 0, 1e4, true);
        s.radius = kCurveDefaultRadiusPerWidth * s.width;
    }
    const bool has_points = j.contains("points"), has_mask = j.contains("mask");
    if (has_points && has_mask) r.fail(path, "give either \"points\" or \"mask\", not both");
    if (!has_points && !has_mask)
        r.fail(path, s.tool == Tool::Comb || s.tool == Tool::Curve
                         ? "missing \"points\""
                         : "missing \"points\" (or \"mask\")");
    if (has_mask) {
        for (const char *k : {"radius", "hardness", "spacing"})
            if (j.contains(k)) r.fail(Reader::member(path, k), "does not apply to a mask stroke");
        std::string mpath = Reader::member(path, "mask");
        s.mask_path = r.string(j["mask"], mpath);
        if (s.mask_path.empty()) r.fail(mpath, "must not be empty");
        s.mask = load_mask(r, s.mask_path, mpath, width, height);
        return s;
    }
    if (j.contains("radius"))
        s.radius = r.number_in(j["radius"], Reader::member(path, "radius"), 0, 1e5, true);
    if (j.contains("hardness"))
        s.hardness = r.number_in(j["hardness"], Reader::member(path, "hardness"), 0, 1);
    if (j.contains("spacing"))
        s.spacing = r.number_in(j["spacing"], Reader::member(path, "spacing"), 0.01, 10);

    std::string ppath = Reader::member(path, "points");
    const json &pts = j["points"];
    if (!pts.is_array()) r.fail(ppath, "must be an array of points, got " + Reader::type_name(pts));
    if (pts.empty()) r.fail(ppath, "must not be empty");
    if (pts.size() > kMaxPointsPerStroke)
        r.fail(ppath, std::to_string(pts.size()) + " points is more than the " +
                          std::to_string(kMaxPointsPerStroke) +
                          " a stroke may have (split it into several strokes)");
    for (size_t i = 0; i < pts.size(); ++i) {
        std::string ip = Reader::element(ppath, i);
        const json &p = pts[i];
        if (!p.is_array() || (p.size() != 2 && p.size() != 3))
            r.fail(ip, "must be [x, y] or [x, y, pressure], got " + Reader::describe(p));
        StrokePoint sp;
        sp.position.x = Float(r.number(p[0], Reader::element(ip, 0)));
        sp.position.y = Float(r.number(p[1], Reader::element(ip, 1)));
        if (!is_finite(sp.position)) r.fail(ip, "must be finite");
        if (p.size() == 3) sp.pressure = r.number_in(p[2], Reader::element(ip, 2), 0, 1);
        s.points.push_back(sp);
    }
    double length = 0;
    for (size_t i = 1; i < s.points.size(); ++i)
        length += glm::length(Vec2f(s.points[i].position - s.points[i - 1].position));
    if (s.tool == Tool::Comb && !(length > 0))
        r.fail(ppath,
               "comb needs at least two distinct points (its target is the stroke's "
               "direction)");
    if (s.tool == Tool::Curve) {
        if (!(length > 0))
            r.fail(ppath,
                   "a curve needs at least two distinct points (it is where the highlight "
                   "runs)");
        if (!(s.radius > s.width))
            r.fail(Reader::member(path, "radius"), "must be > width (" + Reader::fmt(s.width) +
                                                       "): the band must hold the highlight");
        return s;
    }
    double stamps = length / (double(s.spacing) * s.radius);
    if (!(stamps < kMaxStampsPerStroke))
        r.fail(ppath,
               "the stroke would lay more than " + std::to_string(kMaxStampsPerStroke) + " stamps");
    return s;
}

StrokeView parse_view(const Reader &r, const json &j, const std::string &path, size_t index) {
    r.require_object(j, path);
    r.check_keys(j, path, {"name", "camera", "width", "height", "strokes"});
    StrokeView v;
    v.where = r.file() + ": " + path;
    v.name = j.contains("name") ? r.string(j["name"], Reader::member(path, "name"))
                                : "view" + std::to_string(index);
    for (const char *k : {"camera", "width", "height", "strokes"})
        if (!j.contains(k)) r.fail(path, std::string("missing \"") + k + "\"");
    v.width = r.integer(j["width"], Reader::member(path, "width"), 1, kMaxImageSide);
    v.height = r.integer(j["height"], Reader::member(path, "height"), 1, kMaxImageSide);
    const json &cam = j["camera"];
    std::string cpath = Reader::member(path, "camera");
    v.camera_source = cam.dump();
    if (cam.is_string()) {
        v.camera_name = cam.get<std::string>();
        if (v.camera_name.empty()) r.fail(cpath, "must not be empty");
    } else if (cam.is_object()) {
        v.camera = parse_camera(r, cam, cpath);
    } else {
        r.fail(cpath,
               "must be a look-at object {\"eye\", \"target\", \"up\", \"yfov_deg\"} or "
               "the name of a glTF camera, got " +
                   Reader::type_name(cam));
    }
    const json &strokes = j["strokes"];
    std::string spath = Reader::member(path, "strokes");
    if (!strokes.is_array()) r.fail(spath, "must be an array, got " + Reader::type_name(strokes));
    for (size_t i = 0; i < strokes.size(); ++i)
        v.strokes.push_back(
            parse_stroke(r, strokes[i], Reader::element(spath, i), v.width, v.height));
    return v;
}

/// "line L, column C" of a 1-based byte offset into text.
std::string text_position(const std::string &text, size_t byte) {
    size_t line = 1, col = 1;
    for (size_t i = 0; i + 1 < byte && i < text.size(); ++i) {
        if (text[i] == '\n') {
            ++line;
            col = 1;
        } else {
            ++col;
        }
    }
    return "line " + std::to_string(line) + ", column " + std::to_string(col);
}

}  // namespace

StrokeFile parse_strokes(const std::string &text, const std::string &name,
                         const std::string &base_dir) {
    json doc;
    try {
        doc = json::parse(text);
    } catch (const json::parse_error &e) {
        std::string what = e.what();
        // nlohmann's message is "[json.exception.parse_error.101] parse error at ...: why".
        size_t colon = what.find(": ");
        std::string why = colon == std::string::npos ? what : what.substr(colon + 2);
        throw Error(name + ": malformed JSON at " + text_position(text, e.byte) + ": " + why);
    } catch (const json::exception &e) {
        // e.g. out_of_range 406 for a number that overflows (1e999): no value is infinite.
        std::string what = e.what();
        size_t close = what.find("] ");
        throw Error(name + ": malformed JSON: " +
                    (close == std::string::npos ? what : what.substr(close + 2)));
    }
    Reader r(name, base_dir);
    if (!doc.is_object()) throw Error(name + ": the top level must be a JSON object");
    r.check_keys(doc, "", {"microsculpt_strokes", "views"});
    if (!doc.contains("microsculpt_strokes"))
        throw Error(name + ": missing \"microsculpt_strokes\": 1 (not a stroke file?)");
    const json &version = doc["microsculpt_strokes"];
    if (!version.is_number_integer() || version.get<long long>() != 1)
        r.fail("microsculpt_strokes",
               "unsupported version " + version.dump() + " (this build reads version 1)");
    if (!doc.contains("views")) throw Error(name + ": missing \"views\"");
    const json &views = doc["views"];
    if (!views.is_array()) r.fail("views", "must be an array, got " + Reader::type_name(views));
    if (views.empty()) r.fail("views", "must not be empty");
    StrokeFile file;
    file.path = name;
    size_t total_points = 0;
    for (size_t i = 0; i < views.size(); ++i) {
        file.views.push_back(parse_view(r, views[i], Reader::element("views", i), i));
        for (const Stroke &s : file.views.back().strokes) total_points += s.points.size();
        if (total_points > kMaxPointsPerFile)
            r.fail(Reader::element("views", i), "the file has more than " +
                                                    std::to_string(kMaxPointsPerFile) +
                                                    " stroke points in all");
    }
    return file;
}

StrokeFile load_strokes(const std::string &path) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
        throw Error(path + ": is a directory, not a stroke file");
    std::uintmax_t bytes = std::filesystem::file_size(path, ec);
    if (!ec && bytes > kMaxStrokeFileBytes)
        throw Error(path + ": stroke file of " + std::to_string(bytes) +
                    " bytes is larger than the " + std::to_string(kMaxStrokeFileBytes >> 20) +
                    " MiB limit");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path + ": cannot open stroke file");
    std::stringstream ss;
    ss << in.rdbuf();
    if (in.bad()) throw Error(path + ": read error");
    std::string dir = std::filesystem::path(path).parent_path().string();
    return parse_strokes(ss.str(), path, dir);
}

void resolve_strokes(StrokeFile *file, const Scene &scene) {
    const std::string scene_name = scene.path.empty() ? "the scene" : scene.path;
    for (size_t vi = 0; vi < file->views.size(); ++vi) {
        StrokeView &v = file->views[vi];
        if (!v.camera_name.empty()) {
            int c = scene.find_camera(v.camera_name);
            if (c < 0) {
                std::string names;
                for (const Camera &cam : scene.cameras)
                    names += (names.empty() ? "'" : ", '") + cam.name + "'";
                throw Error(v.where + ".camera: no camera named '" + v.camera_name + "' in " +
                            scene_name +
                            (names.empty() ? " (it has no cameras)" : " (cameras: " + names + ")"));
            }
            v.camera = scene.cameras[size_t(c)];
        }
        check_view_lights(v, scene);
    }
    file->resolved = true;
}

void check_view_lights(const StrokeView &view, const Scene &scene) {
    for (const Stroke &s : view.strokes) {
        if (!tool_uses_light(s.tool)) continue;
        if (s.light.kind == StrokeLight::Kind::Index &&
            size_t(s.light.index) >= scene.lights.size())
            throw Error(s.where + ".light: index " + std::to_string(s.light.index) +
                        " out of range (the scene has " + std::to_string(scene.lights.size()) +
                        " light" + (scene.lights.size() == 1 ? "" : "s") + ")");
        if (is_chosen(s.light.kind) && scene.lights.empty() && !scene.environment)
            throw Error(s.where + ".light: \"" + to_string(s.light.kind) +
                        "\" needs a punctual light or an environment map, and the scene has "
                        "neither (add --light or --env)");
    }
}

std::vector<Stamp> lay_stamps(const Stroke &stroke) {
    std::vector<Stamp> stamps;
    const auto &pts = stroke.points;
    if (pts.empty()) return stamps;
    const double step = double(stroke.spacing) * stroke.radius;
    double seg_start = 0;  // arc length at the start of the current segment
    long long k = 0;       // index of the next stamp, at arc length k·step
    Vec2f last_dir(1.f, 0.f);
    bool any_segment = false;
    for (size_t i = 0; i + 1 < pts.size(); ++i) {
        Vec2f a = pts[i].position, b = pts[i + 1].position;
        double len = glm::length(Vec2f(b - a));
        if (!(len > 0)) continue;
        any_segment = true;
        last_dir = Vec2f(b - a) / Float(len);
        const double tol = 1e-3 * step;  // float rounding of the point coordinates
        while (double(k) * step <= seg_start + len + tol) {
            double t = std::clamp((double(k) * step - seg_start) / len, 0.0, 1.0);
            Stamp st;
            st.center = a + Float(t) * (b - a);
            st.pressure = Float((1 - t) * pts[i].pressure + t * pts[i + 1].pressure);
            st.direction = last_dir;
            stamps.push_back(st);
            ++k;
        }
        seg_start += len;
    }
    if (!any_segment) {
        Stamp st;
        st.center = pts.front().position;
        st.pressure = pts.front().pressure;
        stamps.push_back(st);
    }
    return stamps;
}

}  // namespace microsculpt
