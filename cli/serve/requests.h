// cli/serve/requests.h — the bodies of serve's POST routes (server.h): each body parsed,
// checked and turned into its Session call, with the reply (status and JSON) the route
// sends. The HTTP layer (server.cpp) only hands the body over and sends the reply, so this
// is the code that every POST body reaches — what fuzz/fuzz_serve_request.cpp drives
// without a socket.
// A bad body (not JSON, a wrong key or type, a stroke or camera that edit/stroke.h
// refuses) is 400 {"error": "..."} and changes nothing (the message may quote the body's
// bytes: every reply is sent as reply_text(), valid UTF-8); undo/redo with nothing to do are
// 409 {"done": false, ...}.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "serve/session.h"

namespace microsculpt::serve {

/// The largest |exposure| POST /api/view accepts (stops).
constexpr double kMaxExposureStops = 64;

struct Reply {
    int status = 200;
    nlohmann::json body;
};

/// `j` as the text of a reply: bytes that are not UTF-8 (a refused body's bytes, quoted by
/// a JSON parse error) become U+FFFD, where a plain dump() would throw.
std::string reply_text(const nlohmann::json &j);

/// The POST routes post() answers, in the order of server.h.
const std::vector<std::string> &post_routes();

/// Answers POST `route` (one of post_routes()) with request body `body`. microsculpt::Error
/// and JSON errors become 400 with the message; anything else propagates.
Reply post(Session &session, const std::string &route, const std::string &body);

}  // namespace microsculpt::serve
