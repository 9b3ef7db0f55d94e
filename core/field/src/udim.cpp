// core/field/src/udim.cpp — UDIM tile numbers, corners and tile-local uvs (udim.h).
#include "field/udim.h"

namespace microsculpt {

Vec2f udim_origin(int udim) {
    int k = udim - kUdimFirst;
    return Vec2f(Float(k % 10), -Float(k / 10));
}

std::vector<Vec2f> tile_local_uvs(const std::vector<Vec2f> &uvs, int udim) {
    const Vec2f origin = udim_origin(udim);
    std::vector<Vec2f> out(uvs.size());
    for (size_t i = 0; i < uvs.size(); ++i) out[i] = uvs[i] - origin;
    return out;
}

size_t count_udim_straddling(const std::vector<Vec2f> &uv, const std::vector<uint32_t> &indices) {
    size_t n = 0;
    for (size_t t = 0; t + 2 < indices.size(); t += 3) {
        const Vec2f *p[3] = {&uv[indices[t]], &uv[indices[t + 1]], &uv[indices[t + 2]]};
        const int udim = udim_of_triangle(*p[0], *p[1], *p[2]);
        if (udim == 0) continue;
        // The tile's square in tile-local uv: [0, 1]², borders included.
        const Vec2f origin = udim_origin(udim);
        for (const Vec2f *q : p) {
            const double u = double(q->x) - double(origin.x);
            const double v = double(q->y) - double(origin.y);
            if (!(u >= 0 && u <= 1 && v >= 0 && v <= 1)) {
                ++n;
                break;
            }
        }
    }
    return n;
}

}  // namespace microsculpt
