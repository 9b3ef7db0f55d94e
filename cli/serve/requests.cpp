// cli/serve/requests.cpp — the POST bodies of serve's routes and their replies (requests.h).
#include "serve/requests.h"

#include <cmath>

#include "util/error.h"

namespace microsculpt::serve {

using nlohmann::json;

namespace {

json parse_body(const std::string &body) {
    if (body.empty()) return json::object();
    try {
        return json::parse(body);
    } catch (const json::exception &e) {
        throw Error(std::string("request body: not valid JSON (") + e.what() + ")");
    }
}

Reply undo_redo(Session &session, bool done) {
    return {done ? 200 : 409, {{"done", done}, {"generation", session.generation()}}};
}

Reply view(Session &session, const json &body) {
    if (!body.is_object()) throw Error("view: body must be a JSON object");
    for (auto it = body.begin(); it != body.end(); ++it)
        if (it.key() != "camera" && it.key() != "overlay" && it.key() != "exposure" &&
            it.key() != "before" && it.key() != "display_view")
            throw Error("view: unknown key \"" + it.key() +
                        "\" (camera, overlay, exposure, display_view, before)");
    if (body.contains("display_view") && !body["display_view"].is_string())
        throw Error("view: \"display_view\" must be a string (standard, filmic, agx)");
    for (const char *key : {"overlay", "before"})
        if (body.contains(key) && !body[key].is_boolean())
            throw Error(std::string("view: \"") + key + "\" must be true or false");
    if (body.contains("exposure")) {
        const json &e = body["exposure"];
        if (!e.is_number() || !(std::fabs(e.get<double>()) <= kMaxExposureStops))
            throw Error("view: \"exposure\" must be a number of stops in -" +
                        std::to_string(int(kMaxExposureStops)) + ".." +
                        std::to_string(int(kMaxExposureStops)));
    }
    // The view first: an unknown name (an Error) leaves everything unchanged.
    if (body.contains("display_view"))
        session.set_display_view(body["display_view"].get<std::string>());
    if (body.contains("camera")) session.set_view(body["camera"]);
    if (body.contains("overlay")) session.set_overlay(body["overlay"].get<bool>());
    if (body.contains("exposure")) session.set_exposure(body["exposure"].get<float>());
    if (body.contains("before")) session.set_before(body["before"].get<bool>());
    return {200, {{"generation", session.generation()}}};
}

Reply save(Session &session, const json &body) {
    if (!body.is_object()) throw Error("save: body must be a JSON object");
    std::string dir;
    for (auto it = body.begin(); it != body.end(); ++it) {
        if (it.key() != "dir") throw Error("save: unknown key \"" + it.key() + "\" (dir)");
        if (!it->is_string()) throw Error("save: \"dir\" must be a string");
        dir = it->get<std::string>();
    }
    return {200, session.save(dir)};
}

}  // namespace

std::string reply_text(const json &j) {
    return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

const std::vector<std::string> &post_routes() {
    static const std::vector<std::string> routes{"/api/strokes", "/api/undo", "/api/redo",
                                                 "/api/view", "/api/save"};
    return routes;
}

Reply post(Session &session, const std::string &route, const std::string &body) {
    try {
        if (route == "/api/strokes") return {200, session.add_stroke(parse_body(body))};
        if (route == "/api/undo") return undo_redo(session, session.undo());
        if (route == "/api/redo") return undo_redo(session, session.redo());
        if (route == "/api/view") return view(session, parse_body(body));
        if (route == "/api/save") return save(session, parse_body(body));
        throw Error("no POST route " + route);
    } catch (const Error &e) {
        return {400, {{"error", e.what()}}};
    } catch (const json::exception &e) {
        return {400, {{"error", std::string("request: ") + e.what()}}};
    }
}

}  // namespace microsculpt::serve
