// cli/serve/security.cpp — see security.h.
#include "serve/security.h"

#include <random>

namespace microsculpt::serve {

std::string make_token() {
    std::random_device rd;
    static const char *hex = "0123456789abcdef";
    std::string t;
    for (int i = 0; i < 4; ++i) {
        uint32_t v = rd();
        for (int k = 0; k < 8; ++k) t += hex[(v >> (4 * k)) & 15];
    }
    return t;
}

bool token_equals(const std::string &secret, const std::string &given) {
    unsigned diff = unsigned(secret.size() ^ given.size());
    for (size_t i = 0; i < secret.size(); ++i)
        diff |= unsigned(secret[i]) ^ unsigned(i < given.size() ? given[i] : 0);
    return diff == 0 && !secret.empty();
}

bool host_allowed(const std::string &host, int port, const std::string &extra_host) {
    const std::string p = ":" + std::to_string(port);
    return host == "127.0.0.1" + p || host == "localhost" + p ||
           (!extra_host.empty() && host == extra_host + p);
}

bool origin_allowed(const std::string &origin, const std::string &host) {
    return !origin.empty() && origin == "http://" + host;
}

std::string cookie_value(const std::string &header, const std::string &name) {
    size_t pos = 0;
    while (pos < header.size()) {
        size_t end = header.find(';', pos);
        if (end == std::string::npos) end = header.size();
        std::string item = header.substr(pos, end - pos);
        size_t b = item.find_first_not_of(' ');
        if (b != std::string::npos) item = item.substr(b);
        if (item.compare(0, name.size() + 1, name + "=") == 0) return item.substr(name.size() + 1);
        pos = end + 1;
    }
    return "";
}

}  // namespace microsculpt::serve
