// cli/serve/server.cpp — cpp-httplib routes and the request checks (see server.h).
#include "serve/server.h"

#include <httplib.h>
#include <signal.h>

#include <atomic>
#include <cstdio>
#include <thread>

#include "serve/requests.h"
#include "serve/security.h"
#include "serve/serve_page.h"  // generated: kServePage
#include "util/error.h"

namespace microsculpt::serve {

using nlohmann::json;

namespace {

void send_json(httplib::Response &res, const json &j, int status = 200) {
    res.status = status;
    res.set_header("Cache-Control", "no-store");
    res.set_content(reply_text(j), "application/json");
}

void send_error(httplib::Response &res, int status, const std::string &message) {
    send_json(res, json{{"error", message}}, status);
}

/// Wraps a GET handler: microsculpt::Error and JSON type errors become 400 with the message.
template <typename F>
httplib::Server::Handler guarded(F f) {
    return [f](const httplib::Request &req, httplib::Response &res) {
        try {
            f(req, res);
        } catch (const Error &e) {
            send_error(res, 400, e.what());
        } catch (const json::exception &e) {
            send_error(res, 400, std::string("request: ") + e.what());
        }
    };
}

/// GET /api/state's `since`: absent → −1 (the full state); else a decimal serial.
int64_t since_param(const std::string &text) {
    if (text.empty()) return -1;
    if (text.size() > 18 || text.find_first_not_of("0123456789") != std::string::npos)
        throw Error("state: \"since\" must be a strokes_serial (a decimal integer)");
    return std::stoll(text);
}

}  // namespace

sigset_t block_stop_signals() {
    sigset_t signals;
    sigemptyset(&signals);
    sigaddset(&signals, SIGINT);
    sigaddset(&signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);
    return signals;
}

int serve_forever(Session &session, const ServerOptions &opts) {
    sigset_t signals = block_stop_signals();

    httplib::Server svr;
    const std::string token = make_token();
    const std::string extra_host = opts.host == "127.0.0.1" ? "" : opts.host;
    int port = opts.port;
    if (port == 0) {
        port = svr.bind_to_any_port(opts.host);
        if (port < 0) throw Error("serve: cannot listen on " + opts.host);
    } else if (!svr.bind_to_port(opts.host, port)) {
        throw Error("serve: cannot listen on " + opts.host + ":" + std::to_string(port));
    }
    const std::string cookie = "microsculpt_token_" + std::to_string(port);

    svr.set_payload_max_length(kMaxBodyBytes);
    svr.set_pre_routing_handler([&](const httplib::Request &req, httplib::Response &res) {
        const std::string host = req.get_header_value("Host");
        if (!host_allowed(host, port, extra_host)) {
            send_error(res, 403,
                       "Host '" + host + "' is not this server (127.0.0.1:" + std::to_string(port) +
                           " or localhost:" + std::to_string(port) + ")");
            return httplib::Server::HandlerResponse::Handled;
        }
        const std::string given_query = req.get_param_value("token");
        std::string given = given_query;
        if (given.empty()) given = req.get_header_value("X-Microsculpt-Token");
        if (given.empty()) given = cookie_value(req.get_header_value("Cookie"), cookie);
        if (!token_equals(token, given)) {
            send_error(res, 403,
                       "missing or wrong token: open the URL that microsculpt serve "
                       "printed");
            return httplib::Server::HandlerResponse::Handled;
        }
        if (req.method != "GET" && req.method != "HEAD" &&
            !origin_allowed(req.get_header_value("Origin"), host)) {
            send_error(res, 403,
                       "writes need the Origin http://" + host + " (got '" +
                           req.get_header_value("Origin") + "')");
            return httplib::Server::HandlerResponse::Handled;
        }
        if (!given_query.empty())
            res.set_header("Set-Cookie",
                           cookie + "=" + token + "; Path=/; HttpOnly; SameSite=Strict");
        return httplib::Server::HandlerResponse::Unhandled;
    });
    if (opts.log_requests)
        svr.set_logger([](const httplib::Request &req, const httplib::Response &res) {
            if (req.path == "/api/state" && res.status == 200) return;  // the page's polling
            std::fprintf(stderr, "%s %s -> %d\n", req.method.c_str(), req.path.c_str(), res.status);
        });
    svr.set_exception_handler(
        [](const httplib::Request &, httplib::Response &res, std::exception_ptr ep) {
            std::string what = "internal error";
            try {
                if (ep) std::rethrow_exception(ep);
            } catch (const std::exception &e) {
                what = e.what();
            } catch (...) {
            }
            send_error(res, 500, what);
        });

    svr.Get("/", [](const httplib::Request &, httplib::Response &res) {
        res.set_header("Cache-Control", "no-store");
        res.set_header("Content-Security-Policy",
                       "default-src 'self'; img-src 'self' blob:; style-src 'unsafe-inline' "
                       "'self'; script-src 'unsafe-inline' 'self'");
        res.set_content(kServePage, "text/html; charset=utf-8");
    });
    svr.Get("/api/state", guarded([&](const httplib::Request &req, httplib::Response &res) {
                send_json(res, session.state(since_param(req.get_param_value("since"))));
            }));
    svr.Get("/api/frame.png", guarded([&](const httplib::Request &, httplib::Response &res) {
                auto f = session.frame();
                if (!f) return send_error(res, 503, "no frame yet");
                res.set_header("Cache-Control", "no-store");
                res.set_header("X-Frame-Serial", std::to_string(f->serial));
                res.set_header("X-Frame-Spp", std::to_string(f->spp));
                res.set_header("X-Frame-Generation", std::to_string(f->generation));
                res.set_content(f->png, "image/png");
            }));
    svr.Get("/api/overlay.png", guarded([&](const httplib::Request &, httplib::Response &res) {
                auto f = session.frame();
                if (!f || f->overlay_png.empty())
                    return send_error(res, 404, "the field-lines overlay is off");
                res.set_header("Cache-Control", "no-store");
                res.set_header("X-Frame-Generation", std::to_string(f->generation));
                res.set_content(f->overlay_png, "image/png");
            }));
    svr.Get("/api/strokes.json", guarded([&](const httplib::Request &, httplib::Response &res) {
                res.set_header("Cache-Control", "no-store");
                res.set_content(session.stroke_file_text(), "application/json");
            }));
    // The POST bodies are requests.h's: the route hands the body over and sends the reply.
    for (const std::string &route : post_routes())
        svr.Post(route, [&session, route](const httplib::Request &req, httplib::Response &res) {
            Reply reply = post(session, route, req.body);
            send_json(res, reply.body, reply.status);
        });

    std::atomic<bool> signalled{false};
    std::thread waiter([&] {
        int sig = 0;
        sigwait(&signals, &sig);
        signalled = true;
        svr.stop();
    });
    const std::string shown = opts.host == "0.0.0.0" || opts.host.empty() ? "127.0.0.1" : opts.host;
    std::printf("http://%s:%d/?token=%s\n", shown.c_str(), port, token.c_str());
    std::fflush(stdout);
    bool ok = svr.listen_after_bind();
    // listen returned: a signal stopped it (the waiter is done), or it failed and the
    // waiter is woken with a signal of its own.
    if (!signalled) pthread_kill(waiter.native_handle(), SIGTERM);
    waiter.join();
    return ok ? 0 : 1;
}

}  // namespace microsculpt::serve
