// core/edit/src/bake_passes.cpp — the baker's texel passes over a rasterised canvas
// (bake_canvas.h): the sign pass (each texel's sign agrees with its neighbours, so bilinear
// filtering does not cancel directions; DESIGN §6), chart padding (dilation ring by ring),
// and the encoding of the canvas into an image through the codec (field/tangent_codec.h).
// Each pass runs in parallel (TBB) and gives the same texels for any thread count.
#include <tbb/parallel_for.h>

#include <algorithm>

#include "bake_canvas.h"

namespace microsculpt {

namespace {

/// The side of the sign pass's tiles (its first level runs inside each).
constexpr int kSignTile = 64;

}  // namespace

/// Flips texel directions so that neighbours agree (DESIGN §6). Two levels, so that the
/// work runs in parallel and the result does not depend on the thread count:
///  1. inside every 64×64 tile, breadth-first from each piece's first texel (raster
///     order), each texel taking the sign that agrees with its already-signed
///     4-neighbours — a piece is a 4-connected set of covered texels of the tile;
///  2. the pieces of all tiles form a graph whose edge weight between two pieces is the
///     sum of dot products over their adjacent texel pairs across tile borders; it is
///     walked breadth-first (in piece order) and each piece is flipped as a whole to
///     agree with its already-decided neighbours.
void choose_signs(Canvas &cv, int S) {
    const int nt = (S + kSignTile - 1) / kSignTile;
    const size_t ntiles = size_t(nt) * size_t(nt);
    const size_t n = size_t(S) * size_t(S);
    std::vector<int32_t> piece(n, -1);  // piece index within its tile
    std::vector<int32_t> npieces(ntiles, 0);
    auto covered = [&](size_t i) { return cv.mask[i] == kTexelCovered; };
    tbb::parallel_for(size_t(0), ntiles, [&](size_t t) {
        const int x0 = int(t % size_t(nt)) * kSignTile, y0 = int(t / size_t(nt)) * kSignTile;
        const int x1 = std::min(S, x0 + kSignTile), y1 = std::min(S, y0 + kSignTile);
        std::vector<uint32_t> queue;
        for (int y = y0; y < y1; ++y)
            for (int x = x0; x < x1; ++x) {
                size_t seed = size_t(y) * size_t(S) + size_t(x);
                if (!covered(seed) || piece[seed] >= 0) continue;
                const int32_t id = npieces[t]++;
                piece[seed] = id;
                queue.assign(1, uint32_t(seed));
                for (size_t head = 0; head < queue.size(); ++head) {
                    const size_t p = queue[head];
                    const int px = int(p % size_t(S)), py = int(p / size_t(S));
                    const int nb[4][2] = {{px - 1, py}, {px + 1, py}, {px, py - 1}, {px, py + 1}};
                    for (const auto &c : nb) {
                        if (c[0] < x0 || c[0] >= x1 || c[1] < y0 || c[1] >= y1) continue;
                        size_t q = size_t(c[1]) * size_t(S) + size_t(c[0]);
                        if (!covered(q) || piece[q] >= 0) continue;
                        // Vote with the already-signed 4-neighbours inside the tile.
                        Float sum = 0;
                        const int qx = c[0], qy = c[1];
                        const int vb[4][2] = {
                            {qx - 1, qy}, {qx + 1, qy}, {qx, qy - 1}, {qx, qy + 1}};
                        for (const auto &r : vb) {
                            if (r[0] < x0 || r[0] >= x1 || r[1] < y0 || r[1] >= y1) continue;
                            size_t ri = size_t(r[1]) * size_t(S) + size_t(r[0]);
                            if (piece[ri] >= 0) sum += glm::dot(cv.dir[q], cv.dir[ri]);
                        }
                        if (sum < 0) cv.dir[q] = -cv.dir[q];
                        piece[q] = id;
                        queue.push_back(uint32_t(q));
                    }
                }
            }
    });
    std::vector<int32_t> first(ntiles + 1, 0);
    for (size_t t = 0; t < ntiles; ++t) first[t + 1] = first[t] + npieces[t];
    const int32_t total = first[ntiles];
    if (total == 0) return;
    auto gid = [&](size_t i) {
        return first[(size_t(i / size_t(S)) / kSignTile) * size_t(nt) +
                     (i % size_t(S)) / kSignTile] +
               piece[i];
    };
    // Cross-border weights per tile (right and bottom borders), summed per piece pair.
    struct Edge {
        int32_t a, b;
        Float w;
    };
    std::vector<std::vector<Edge>> tile_edges(ntiles);
    tbb::parallel_for(size_t(0), ntiles, [&](size_t t) {
        const int x0 = int(t % size_t(nt)) * kSignTile, y0 = int(t / size_t(nt)) * kSignTile;
        const int x1 = std::min(S, x0 + kSignTile), y1 = std::min(S, y0 + kSignTile);
        std::vector<Edge> &out = tile_edges[t];
        auto link = [&](size_t p, size_t q) {
            if (!covered(p) || !covered(q)) return;
            out.push_back({gid(p), gid(q), glm::dot(cv.dir[p], cv.dir[q])});
        };
        if (x1 < S)
            for (int y = y0; y < y1; ++y)
                link(size_t(y) * size_t(S) + size_t(x1 - 1), size_t(y) * size_t(S) + size_t(x1));
        if (y1 < S)
            for (int x = x0; x < x1; ++x)
                link(size_t(y1 - 1) * size_t(S) + size_t(x), size_t(y1) * size_t(S) + size_t(x));
        std::stable_sort(out.begin(), out.end(), [](const Edge &l, const Edge &r) {
            return l.a != r.a ? l.a < r.a : l.b < r.b;
        });
        std::vector<Edge> merged;
        for (const Edge &e : out) {
            if (!merged.empty() && merged.back().a == e.a && merged.back().b == e.b)
                merged.back().w += e.w;
            else
                merged.push_back(e);
        }
        out.swap(merged);
    });
    // Adjacency (both directions), in tile order.
    std::vector<int32_t> degree(size_t(total) + 1, 0);
    for (const auto &list : tile_edges)
        for (const Edge &e : list) ++degree[size_t(e.a) + 1], ++degree[size_t(e.b) + 1];
    for (size_t i = 0; i < size_t(total); ++i) degree[i + 1] += degree[i];
    std::vector<std::pair<int32_t, Float>> adj(static_cast<size_t>(degree[size_t(total)]));
    {
        std::vector<int32_t> fill(degree.begin(), degree.end() - 1);
        for (const auto &list : tile_edges)
            for (const Edge &e : list) {
                adj[size_t(fill[size_t(e.a)]++)] = {e.b, e.w};
                adj[size_t(fill[size_t(e.b)]++)] = {e.a, e.w};
            }
    }
    std::vector<int8_t> flip(size_t(total), 0);  // 0 undecided, ±1
    std::vector<int32_t> queue;
    for (int32_t seed = 0; seed < total; ++seed) {
        if (flip[size_t(seed)]) continue;
        flip[size_t(seed)] = 1;
        queue.assign(1, seed);
        for (size_t head = 0; head < queue.size(); ++head) {
            const int32_t c = queue[head];
            for (int32_t k = degree[size_t(c)]; k < degree[size_t(c) + 1]; ++k) {
                const int32_t d = adj[size_t(k)].first;
                if (flip[size_t(d)]) continue;
                Float vote = 0;
                for (int32_t j = degree[size_t(d)]; j < degree[size_t(d) + 1]; ++j)
                    vote += adj[size_t(j)].second * Float(flip[size_t(adj[size_t(j)].first)]);
                flip[size_t(d)] = vote < 0 ? -1 : 1;
                queue.push_back(d);
            }
        }
    }
    tbb::parallel_for(0, S, [&](int y) {
        for (int x = 0; x < S; ++x) {
            size_t i = size_t(y) * size_t(S) + size_t(x);
            if (piece[i] >= 0 && flip[size_t(gid(i))] < 0) cv.dir[i] = -cv.dir[i];
        }
    });
}

/// Dilates the charts by `rings` texels: ring r takes the sign-aligned average of its
/// 8-neighbours filled before it. Returns the number of texels filled.
uint64_t pad(Canvas &cv, int S, int rings) {
    if (rings <= 0) return 0;
    auto filled = [&](size_t i, int ring) {
        return cv.mask[i] != kTexelEmpty && int(cv.mask[i]) - int(kTexelCovered) < ring;
    };
    auto for_neighbours = [&](size_t i, auto &&f) {
        const int x = int(i % size_t(S)), y = int(i / size_t(S));
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                if (!dx && !dy) continue;
                int nx = x + dx, ny = y + dy;
                if (nx < 0 || ny < 0 || nx >= S || ny >= S) continue;
                f(size_t(ny) * size_t(S) + size_t(nx));
            }
    };
    // Rows in parallel; each row's border texels in order, concatenated by row.
    std::vector<std::vector<uint32_t>> rows(static_cast<size_t>(S));
    tbb::parallel_for(0, S, [&](int y) {
        for (int x = 0; x < S; ++x) {
            size_t i = size_t(y) * size_t(S) + size_t(x);
            if (cv.mask[i] != kTexelCovered) continue;
            bool border = false;
            for_neighbours(i, [&](size_t j) { border |= cv.mask[j] == kTexelEmpty; });
            if (border) rows[size_t(y)].push_back(uint32_t(i));
        }
    });
    std::vector<uint32_t> frontier;
    for (auto &r : rows) frontier.insert(frontier.end(), r.begin(), r.end());
    rows.clear();
    uint64_t total = 0;
    std::vector<uint32_t> cand;
    std::vector<Vec3f> new_dir;
    std::vector<Float> new_s;
    for (int ring = 1; ring <= rings && !frontier.empty(); ++ring) {
        cand.clear();
        for (uint32_t f : frontier)
            for_neighbours(f, [&](size_t j) {
                if (cv.mask[j] == kTexelEmpty) cand.push_back(uint32_t(j));
            });
        std::sort(cand.begin(), cand.end());
        cand.erase(std::unique(cand.begin(), cand.end()), cand.end());
        new_dir.assign(cand.size(), Vec3f(0.f));
        new_s.assign(cand.size(), 0.f);
        tbb::parallel_for(size_t(0), cand.size(), [&](size_t c) {
            Vec3f sum(0.f), first(0.f);
            Float s = 0, cnt = 0;
            for_neighbours(cand[c], [&](size_t j) {
                if (!filled(j, ring)) return;
                Vec3f v = cv.dir[j];
                if (cnt == 0) first = v;
                if (glm::dot(v, first) < 0) v = -v;
                sum += v;
                s += cv.strength[j];
                cnt += 1;
            });
            Float l = glm::length(sum);
            new_dir[c] = l > 1e-6f ? sum / l : first;
            new_s[c] = cnt > 0 ? s / cnt : 0.f;
        });
        for (size_t c = 0; c < cand.size(); ++c) {
            cv.dir[cand[c]] = new_dir[c];
            cv.strength[cand[c]] = new_s[c];
            cv.mask[cand[c]] = uint8_t(int(kTexelCovered) + ring);
        }
        total += cand.size();
        frontier.swap(cand);
    }
    return total;
}

Image encode_canvas(const Canvas &cv, int S, TangentEncoding enc) {
    const int nc = encoding_channels(enc);
    const Vec4f neutral = neutral_texel(enc);
    Image img(S, S, nc);
    tbb::parallel_for(0, S, [&](int y) {
        for (int x = 0; x < S; ++x) {
            size_t i = size_t(y) * size_t(S) + size_t(x);
            bool has = cv.mask[i] != kTexelEmpty;
            const Vec3f &v = cv.dir[i];
            switch (enc) {
            case TangentEncoding::Khr:
                img.set_rgb(x, y, has ? encode_khr(Vec2f(v), cv.strength[i]) : Vec3f(neutral));
                break;
            case TangentEncoding::Rotation:
                img.at(x, y, 0) = has ? encode_rotation(Vec2f(v)) : neutral.x;
                break;
            case TangentEncoding::Object:
                img.set_rgb(x, y, has ? encode_object(v) : Vec3f(neutral));
                break;
            }
        }
    });
    return img;
}

}  // namespace microsculpt
