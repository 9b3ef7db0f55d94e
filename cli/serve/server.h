// cli/serve/server.h — the HTTP front of `microsculpt serve`: routes, checks, the page.
//
// Routes (every one behind the checks of security.h; errors are JSON {"error": "..."}
// with a 4xx status, and the server goes on):
//   GET  /                  the page (cli/serve/page/index.html, embedded at build time)
//   GET  /api/state         views, the applied strokes with their reports (tool, light,
//                           residual_deg for curves when the engine reports it; a curve
//                           run's reports are of its joint solve), strokes_serial and
//                           applied (how many), redo depth, lights, tools (name,
//                           uses_light, keys: edit/stroke.h's table), curve_defaults,
//                           exposure, before, render progress (frame serial, spp,
//                           generation; the running pass's spp, rendering_spp, 0 between
//                           passes; how many passes edits stopped, passes_cancelled),
//                           field hash
//   GET  /api/state?since=N the same without "strokes" when N is the current
//                           strokes_serial, and never with "tools", "lights" or
//                           "curve_defaults" (they do not change): the page's 100 ms poll
//   GET  /api/frame.png     the latest frame (headers X-Frame-Serial, X-Frame-Spp,
//                           X-Frame-Generation)
//   GET  /api/overlay.png   the field-lines overlay of the latest frame (404 when off)
//   GET  /api/strokes.json  the §5 stroke file of the applied strokes
//   POST /api/strokes       body: one §5 stroke object → its report (the light used;
//                           solved_with: how many earlier curves were solved with it)
//   POST /api/undo, /api/redo
//   POST /api/view          body: any of {"camera": §5 camera}, {"overlay": bool},
//                           {"exposure": stops} (re-encodes the shown frame, no re-render),
//                           {"before": bool} (render the field as loaded / as edited)
//   POST /api/save          body: {} or {"dir": "relative/sub/folder"} → written paths
// The POST bodies are parsed and answered by requests.h (post()); this file only routes them.
// serve_forever() listens until SIGINT/SIGTERM, then returns 0.
#pragma once

#include <signal.h>

#include <string>

#include "serve/session.h"

namespace microsculpt::serve {

struct ServerOptions {
    std::string host = "127.0.0.1";
    int port = 0;  ///< 0: a free port
    bool log_requests = false;
};

/// Blocks SIGINT and SIGTERM in the calling thread and every thread it starts later:
/// serve_forever waits for them in one thread and stops the server (nothing async-unsafe
/// runs in a signal handler). Call it before any thread exists (TBB, the renderer).
sigset_t block_stop_signals();

/// Binds (Error when it cannot), prints the URL with the token on stdout, serves.
int serve_forever(Session &session, const ServerOptions &opts);

}  // namespace microsculpt::serve
