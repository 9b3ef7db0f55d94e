// cli/serve/security.h — the request checks of `microsculpt serve` (DESIGN §10), as pure
// functions of the request's parts so each rule reads on its own.
//
//  - Host: must name this server — "127.0.0.1:PORT", "localhost:PORT" or, when --host H
//    was given, "H:PORT" — else a DNS-rebinding page could reach the server under a
//    foreign name.
//  - Token: a random 128-bit token (32 hex digits) printed in the URL; every request must
//    carry it as the `token` query parameter, the cookie microsculpt_token_PORT (set on the
//    first visit with the query token; HttpOnly, SameSite=Strict) or the header
//    X-Microsculpt-Token. Compared in constant time.
//  - Writes (every POST) need an Origin header equal to "http://" + the request's (valid)
//    Host: a page of another origin cannot post, and scripts send the header explicitly.
// Bodies are limited by the HTTP layer (kMaxBodyBytes).
#pragma once

#include <cstddef>
#include <string>

namespace microsculpt::serve {

constexpr size_t kMaxBodyBytes = size_t(1) << 20;

/// 32 hex digits from std::random_device.
std::string make_token();
/// Whether `given` equals the non-empty `secret`, in a time that depends only on the
/// secret's length (no early exit on the first differing character).
bool token_equals(const std::string &secret, const std::string &given);
/// Whether `host_header` names this server (see above); `extra_host` is --host or "".
bool host_allowed(const std::string &host_header, int port, const std::string &extra_host);
/// Whether a write's Origin is this server's own, given a Host that passed host_allowed.
bool origin_allowed(const std::string &origin, const std::string &host_header);
/// The value of cookie `name` in a Cookie header, or "".
std::string cookie_value(const std::string &cookie_header, const std::string &name);

}  // namespace microsculpt::serve
