// core/edit/src/tangent_map.cpp — the tangent-map baker and its texel encodings (tangent_map.h).
// It owns the UV-space rasteriser (binning of triangles to 64×64-texel tiles, k×k
// supersampling at sub-texel centres, the conservative nearest-point fallback), the
// per-sample field evaluation that mirrors interaction.cpp (frame, line-field
// interpolation, or the KHR texture of an unedited mesh), the line-field averaging of a
// texel's samples, the breadth-first texel sign pass, chart padding, UDIM tiling, and
// writing the tiles atomically as EXR or PNG.
#include "edit/tangent_map.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <map>

#include "field/line_field.h"
#include "field/tangent.h"
#include "field/uv_raster.h"
#include "util/error.h"
#include "util/limits.h"

namespace microsculpt {

const char *to_string(TangentEncoding e) {
    switch (e) {
    case TangentEncoding::Khr: return "khr";
    case TangentEncoding::Rotation: return "rotation";
    case TangentEncoding::Object: return "object";
    }
    return "?";
}

TangentEncoding parse_tangent_encoding(const std::string &name) {
    if (name == "khr") return TangentEncoding::Khr;
    if (name == "rotation") return TangentEncoding::Rotation;
    if (name == "object") return TangentEncoding::Object;
    throw Error("unknown tangent-map encoding '" + name + "' (expected khr, rotation or object)");
}

int encoding_channels(TangentEncoding e) { return e == TangentEncoding::Rotation ? 1 : 3; }

Vec2f groove_to_tangent_space(const Vec3f &groove, const TangentFrame &f, bool grooves) {
    Vec3f s = grooves ? groove : groove_to_stretch(groove, f.n);
    Vec2f d(glm::dot(s, f.t), glm::dot(s, f.b));
    Float l2 = glm::dot(d, d);
    return l2 > 1e-20f ? d * (1.f / std::sqrt(l2)) : Vec2f(1, 0);
}

bool tangent_space_to_groove(const Vec2f &d, const TangentFrame &f, bool grooves, Vec3f *groove) {
    Vec3f s = d.x * f.t + d.y * f.b;
    return project_to_tangent_plane(grooves ? s : stretch_to_groove(s, f.n), f.n, groove);
}

Vec3f encode_khr(const Vec2f &d, Float strength) {
    return Vec3f(d.x * 0.5f + 0.5f, d.y * 0.5f + 0.5f, std::clamp(strength, 0.f, 1.f));
}

bool decode_khr(const Vec3f &rgb, Vec2f *d, Float *strength) {
    *strength = rgb.z;
    *d = decode_khr_direction(Vec2f(rgb.x, rgb.y));
    Vec2f v(rgb.x * 2.f - 1.f, rgb.y * 2.f - 1.f);
    return glm::dot(v, v) > 1e-12f;
}

Float encode_rotation(const Vec2f &d) {
    Float a = std::atan2(d.y, d.x) * kInv2Pi;
    if (a < 0) a += 1.f;
    return a >= 1.f ? 0.f : a;
}

Vec2f decode_rotation(Float value) {
    Float a = value * 2.f * kPi;
    return Vec2f(std::cos(a), std::sin(a));
}

Vec3f encode_object(const Vec3f &s) { return s * 0.5f + Vec3f(0.5f); }

bool decode_object(const Vec3f &rgb, Vec3f *s) {
    Vec3f v = rgb * 2.f - Vec3f(1.f);
    Float l2 = glm::dot(v, v);
    if (!(l2 > 1e-12f)) return false;
    *s = v * (1.f / std::sqrt(l2));
    return true;
}

Vec4f encode_texel(TangentEncoding e, const Vec3f &groove, Float strength, const TangentFrame &f,
                   bool grooves, Float rotation) {
    if (e == TangentEncoding::Object) {
        Vec3f s = grooves ? groove : groove_to_stretch(groove, f.n);
        return Vec4f(encode_object(s), 0.f);
    }
    Vec2f d = rotate_2d(groove_to_tangent_space(groove, f, grooves), std::cos(rotation),
                        -std::sin(rotation));
    if (e == TangentEncoding::Rotation) return Vec4f(encode_rotation(d), 0.f, 0.f, 0.f);
    return Vec4f(encode_khr(d, strength), 0.f);
}

bool decode_texel(TangentEncoding e, const Vec4f &texel, const TangentFrame &f, bool grooves,
                  Vec3f *groove, Float *strength, Float rotation) {
    *strength = 1.f;
    if (e == TangentEncoding::Object) {
        Vec3f s;
        if (!decode_object(Vec3f(texel), &s)) return false;
        return project_to_tangent_plane(grooves ? s : stretch_to_groove(s, f.n), f.n, groove);
    }
    Vec2f d;
    bool has_direction = true;
    if (e == TangentEncoding::Rotation)
        d = decode_rotation(texel.x);
    else
        has_direction = decode_khr(Vec3f(texel), &d, strength);
    d = rotate_2d(d, std::cos(rotation), std::sin(rotation));
    return tangent_space_to_groove(d, f, grooves, groove) && has_direction;
}

namespace {

constexpr int kTile = 64;

/// Line-field accumulator of one texel: doubled-angle sum (a, b) in tangent space, or a
/// sign-aligned sum (a, b, c) in object space; strength sum; sample count.
struct Accum {
    Float a = 0, b = 0, c = 0, s = 0, w = 0;
};

/// Per-mesh constants of the field evaluation.
struct Evaluator {
    const Mesh *mesh = nullptr;
    const std::vector<Vec4f> *tangents = nullptr;
    bool object = false;
    bool grooves = false;
    Float out_c = 1, out_s = 0;  ///< rotation by −rotation of the written direction
    // Unedited KHR data evaluated from the material (AsRendered).
    bool khr = false;
    const Texture *texture = nullptr;
    TextureRef ref;
    const std::vector<Vec2f> *tex_uvs = nullptr;
    KhrRotation mat_rot;  ///< the material's anisotropyRotation
};

/// One triangle's vertex data, gathered once per (triangle, tile).
struct TriangleData {
    uint32_t i[3];
    Vec3f n[3], t[3], u[3];
    Float s[3];
    Float w;
    Vec2f tuv[3];
    Vec3f face_n;
};

TriangleData gather(const Evaluator &ev, uint32_t tri) {
    const Mesh &m = *ev.mesh;
    TriangleData d;
    for (int k = 0; k < 3; ++k) {
        uint32_t v = m.indices[3 * size_t(tri) + size_t(k)];
        d.i[k] = v;
        d.n[k] = m.normals[v];
        d.t[k] = Vec3f((*ev.tangents)[v]);
        d.u[k] = m.direction[v];
        d.s[k] = m.strength.empty() ? 1.f : m.strength[v];
        d.tuv[k] = ev.tex_uvs ? (*ev.tex_uvs)[v] : Vec2f(0.f);
    }
    d.w = (*ev.tangents)[d.i[0]].w;
    Vec3f fn = glm::cross(m.positions[d.i[1]] - m.positions[d.i[0]],
                          m.positions[d.i[2]] - m.positions[d.i[0]]);
    Float fl = glm::length(fn);
    fn = fl > 0 ? fn / fl : Vec3f(0, 1, 0);
    if (glm::dot(fn, d.n[0] + d.n[1] + d.n[2]) < 0) fn = -fn;
    d.face_n = fn;
    return d;
}

/// The fast form of evaluate() for tangent-space encodings: the same interpolation and
/// the same field.h conversions, without the intermediate normalisations that do not
/// change a direction (the tangent, the interpolated groove and the stretch are only
/// used through ratios). Returns false when a vector degenerates; evaluate() then takes
/// the reference path, which handles every fallback as interaction.cpp does.
inline bool evaluate_fast(const Evaluator &ev, const TriangleData &d, const Vec3f &b, Vec3f *out,
                          Float *strength) {
    Vec3f ns = b.x * d.n[0] + b.y * d.n[1] + b.z * d.n[2];
    Float n2 = glm::dot(ns, ns);
    if (!(n2 > 1e-20f)) return false;
    ns *= 1.f / std::sqrt(n2);
    Vec3f tt = b.x * d.t[0] + b.y * d.t[1] + b.z * d.t[2];
    Vec3f T = tt - glm::dot(tt, ns) * ns;  // ⟂ n, unnormalised
    Float tl2 = glm::dot(T, T);
    if (!(tl2 > 1e-12f * glm::dot(tt, tt)) || !(tl2 > 1e-30f)) return false;
    Vec3f B = glm::cross(ns, T) * d.w;  // |B| = |T|
    Vec3f groove;
    Float s;
    if (ev.khr) {
        Vec2f dir(1.f, 0.f);
        s = 1.f;
        if (ev.texture) {
            Vec2f uv = b.x * d.tuv[0] + b.y * d.tuv[1] + b.z * d.tuv[2];
            Vec4f a = ev.texture->sample(ev.ref.transform(uv));
            dir = decode_khr_direction(Vec2f(a.x, a.y));
            s = a.z;
        }
        Vec2f r = rotate_2d(dir, ev.mat_rot.c, ev.mat_rot.s);
        groove = stretch_to_groove(r.x * T + r.y * B, ns);
    } else {
        groove = b.x * d.u[0] + b.y * align_sign(d.u[1], d.u[0]) + b.z * align_sign(d.u[2], d.u[0]);
        s = b.x * d.s[0] + b.y * d.s[1] + b.z * d.s[2];
    }
    Vec3f v = ev.grooves ? groove : groove_to_stretch(groove, ns);
    Vec2f t2(glm::dot(v, T), glm::dot(v, B));
    Float l2 = glm::dot(t2, t2);
    if (!(l2 > 1e-12f * tl2 * glm::dot(groove, groove)) || !(l2 > 1e-30f)) return false;
    t2 = rotate_2d(t2 * (1.f / std::sqrt(l2)), ev.out_c, ev.out_s);
    *out = Vec3f(t2, 0.f);
    *strength = std::clamp(s, 0.f, 1.f);
    return true;
}

/// The value written for barycentrics b of triangle d: tangent-space direction (x, y, 0)
/// or object-space direction, and the strength multiplier.
void evaluate(const Evaluator &ev, const TriangleData &d, const Vec3f &b, Vec3f *out,
              Float *strength) {
    if (!ev.object && evaluate_fast(ev, d, b, out, strength)) return;
    Vec3f ns = b.x * d.n[0] + b.y * d.n[1] + b.z * d.n[2];
    Float nsl = glm::length(ns);
    ns = nsl > 0 ? ns / nsl : d.face_n;
    TangentFrame f;
    Vec3f tt = b.x * d.t[0] + b.y * d.t[1] + b.z * d.t[2];
    bool has_frame = make_tangent_frame(ns, tt, d.w, &f);
    Vec3f groove;
    bool have = false;
    Float s = 1.f;
    if (ev.khr && has_frame) {
        Vec2f dir(1.f, 0.f);
        if (ev.texture) {
            Vec2f uv = b.x * d.tuv[0] + b.y * d.tuv[1] + b.z * d.tuv[2];
            Vec4f a = ev.texture->sample(ev.ref.transform(uv));
            dir = decode_khr_direction(Vec2f(a.x, a.y));
            s = a.z;
        }
        have = khr_direction_to_groove(dir, ev.mat_rot, f, &groove);
    } else {
        have = interpolate_line_field(d.u[0], d.u[1], d.u[2], b, ns, &groove);
        s = b.x * d.s[0] + b.y * d.s[1] + b.z * d.s[2];
    }
    if (!have) groove = has_frame ? f.t : arbitrary_tangent(ns);
    *strength = std::clamp(s, 0.f, 1.f);
    if (ev.object) {
        *out = ev.grooves ? groove : groove_to_stretch(groove, ns);
    } else {
        Vec2f t2 = rotate_2d(groove_to_tangent_space(groove, f, ev.grooves), ev.out_c, ev.out_s);
        *out = Vec3f(t2, 0.f);
    }
}

inline void accumulate(Accum &acc, bool object, const Vec3f &v, Float strength) {
    if (object) {
        Vec3f x = v;
        if (acc.a * x.x + acc.b * x.y + acc.c * x.z < 0) x = -x;
        acc.a += x.x;
        acc.b += x.y;
        acc.c += x.z;
    } else {
        acc.a += v.x * v.x - v.y * v.y;
        acc.b += 2.f * v.x * v.y;
    }
    acc.s += strength;
    acc.w += 1.f;
}

/// The averaged direction (unit) and strength of an accumulator with w > 0.
inline void resolve(const Accum &acc, bool object, Vec3f *v, Float *strength) {
    *strength = acc.s / acc.w;
    if (object) {
        Vec3f x(acc.a, acc.b, acc.c);
        Float l = glm::length(x);
        *v = l > 0 ? x / l : Vec3f(1, 0, 0);
    } else {
        // Half the doubled angle: (cos θ, sin θ) from (cos 2θ, sin 2θ), θ ∈ (−90°, 90°].
        Float r = std::sqrt(acc.a * acc.a + acc.b * acc.b);
        if (!(r > 0)) {
            *v = Vec3f(1, 0, 0);
            return;
        }
        Float c2 = acc.a / r;
        Float c = std::sqrt(std::max(0.f, 0.5f * (1.f + c2)));
        Float s = std::sqrt(std::max(0.f, 0.5f * (1.f - c2)));
        *v = Vec3f(c, acc.b < 0 ? -s : s, 0.f);
    }
}

/// One placement of a triangle on a canvas: triangle index and integer UV shift.
struct Placement {
    uint32_t tri;
    int32_t sx, sy;
};

/// One output tile (a UDIM tile, or the single wrapped texture) while baking.
struct Canvas {
    int udim = 1001;
    std::vector<Placement> placements;
    std::vector<Vec3f> dir;  ///< per texel direction (sign chosen later)
    std::vector<Float> strength;
    std::vector<uint8_t> mask;
};

class Baker {
  public:
    Baker(const Evaluator &ev, const Mesh &mesh, const BakeOptions &o)
        : m_ev(ev), m_mesh(mesh), m_o(o), m_size(o.size) {}

    uint64_t samples = 0;

    void rasterize(Canvas &cv) {
        const int S = m_size;
        const int nt = (S + kTile - 1) / kTile;
        const size_t ntiles = size_t(nt) * size_t(nt);
        cv.dir.assign(size_t(S) * size_t(S), Vec3f(0.f));
        cv.strength.assign(size_t(S) * size_t(S), 0.f);
        cv.mask.assign(size_t(S) * size_t(S), kTexelEmpty);
        // Bin placements to tiles (counting sort keeps triangle order within a tile).
        std::vector<uint32_t> start(ntiles + 1, 0);
        auto tile_range = [&](const Placement &pl, int *tx0, int *ty0, int *tx1, int *ty1) {
            Vec2f p[3];
            texel_coords(pl, p);
            Float x0 = std::min({p[0].x, p[1].x, p[2].x}), x1 = std::max({p[0].x, p[1].x, p[2].x});
            Float y0 = std::min({p[0].y, p[1].y, p[2].y}), y1 = std::max({p[0].y, p[1].y, p[2].y});
            int ix0 = std::max(0, int(std::floor(x0))), ix1 = std::min(S - 1, int(std::floor(x1)));
            int iy0 = std::max(0, int(std::floor(y0))), iy1 = std::min(S - 1, int(std::floor(y1)));
            if (ix0 > ix1 || iy0 > iy1) return false;
            *tx0 = ix0 / kTile, *tx1 = ix1 / kTile, *ty0 = iy0 / kTile, *ty1 = iy1 / kTile;
            return true;
        };
        for (const Placement &pl : cv.placements) {
            int tx0, ty0, tx1, ty1;
            if (!tile_range(pl, &tx0, &ty0, &tx1, &ty1)) continue;
            for (int ty = ty0; ty <= ty1; ++ty)
                for (int tx = tx0; tx <= tx1; ++tx) ++start[size_t(ty) * nt + size_t(tx) + 1];
        }
        for (size_t i = 0; i < ntiles; ++i) start[i + 1] += start[i];
        std::vector<uint32_t> bins(start[ntiles]);
        {
            std::vector<uint32_t> fill(start.begin(), start.end() - 1);
            for (size_t k = 0; k < cv.placements.size(); ++k) {
                int tx0, ty0, tx1, ty1;
                if (!tile_range(cv.placements[k], &tx0, &ty0, &tx1, &ty1)) continue;
                for (int ty = ty0; ty <= ty1; ++ty)
                    for (int tx = tx0; tx <= tx1; ++tx)
                        bins[fill[size_t(ty) * nt + size_t(tx)]++] = uint32_t(k);
            }
        }
        std::vector<uint64_t> tile_samples(ntiles, 0);
        tbb::parallel_for(
            tbb::blocked_range<size_t>(0, ntiles, 1), [&](const tbb::blocked_range<size_t> &r) {
                std::vector<Accum> prim, fb;
                for (size_t t = r.begin(); t != r.end(); ++t) {
                    if (start[t] == start[t + 1]) continue;
                    tile_samples[t] =
                        bake_tile(cv, int(t % size_t(nt)) * kTile, int(t / size_t(nt)) * kTile,
                                  &bins[start[t]], start[t + 1] - start[t], prim, fb);
                }
            });
        for (uint64_t s : tile_samples) samples += s;
    }

  private:
    void texel_coords(const Placement &pl, Vec2f p[3]) const {
        const Float S = Float(m_size);
        for (int k = 0; k < 3; ++k) {
            const Vec2f &uv = m_mesh.uv0[m_mesh.indices[3 * size_t(pl.tri) + size_t(k)]];
            p[k] = Vec2f((uv.x + Float(pl.sx)) * S, (uv.y + Float(pl.sy)) * S);
        }
    }

    /// Plane equations Q(x, y) = c + dx·x + dy·y (tile texel coordinates) of one
    /// triangle's interpolated normal (0–2), tangent (3–5), sign-aligned groove sum
    /// (6–8, aligned to vertex 0 as interpolate_line_field aligns) and strength (9).
    struct Planes {
        Float c[10], dx[10], dy[10];
    };

    static void make_planes(const TriangleData &td, const Float A[3], const Float B[3],
                            const Float C[3], Float inv_area, Planes *p) {
        const Vec3f g[3] = {td.u[0], align_sign(td.u[1], td.u[0]), align_sign(td.u[2], td.u[0])};
        for (int j = 0; j < 10; ++j) {
            p->c[j] = p->dx[j] = p->dy[j] = 0;
            for (int e = 0; e < 3; ++e) {
                Float q = j < 3   ? td.n[e][j]
                          : j < 6 ? td.t[e][j - 3]
                          : j < 9 ? g[e][j - 6]
                                  : td.s[e];
                p->c[j] += q * C[e] * inv_area;
                p->dx[j] += q * A[e] * inv_area;
                p->dy[j] += q * B[e] * inv_area;
            }
        }
    }

    /// The k×k samples of texel (x, y) inside one triangle, four at a time: the
    /// computation of evaluate_fast in 4-wide vector arithmetic (GCC/Clang vector
    /// extensions), the groove/stretch conversions still done by field.h per lane.
    /// Lanes whose vectors degenerate take evaluate(). Samples are accumulated in sample
    /// order, as the scalar path does. Returns the number of samples inside.
    template <bool kKhr, bool kGrooves>
    int sample_texel4(const TriangleData &td, const Planes &p, const Float A[3], const Float B[3],
                      const Float C[3], const bool top_left[3], Float inv_area, int x, int y,
                      Accum &acc) const {
        typedef float F4 __attribute__((vector_size(16)));
        typedef int I4 __attribute__((vector_size(16)));
        const int k = m_o.supersample, K = k * k;
        const Float inv_k = 1.f / Float(k);
        const Float rc = m_ev.out_c, rs = m_ev.out_s;
        const Float rot_c2 = rc * rc - rs * rs, rot_s2 = 2.f * rc * rs;
        const Vec2f kd = rotate_2d(Vec2f(1.f, 0.f), m_ev.mat_rot.c, m_ev.mat_rot.s);
        const Float w = td.w;
        int count = 0;
        for (int base = 0; base < K; base += 4) {
            F4 sx = F4{}, sy = F4{};
            I4 valid = I4{};
            for (int l = 0; l < 4; ++l) {
                int idx = std::min(base + l, K - 1);
                sx[l] = Float(x) + (Float(idx % k) + 0.5f) * inv_k;
                sy[l] = Float(y) + (Float(idx / k) + 0.5f) * inv_k;
                valid[l] = base + l < K ? -1 : 0;
            }
            F4 e0 = A[0] * sx + B[0] * sy + C[0];
            F4 e1 = A[1] * sx + B[1] * sy + C[1];
            F4 e2 = A[2] * sx + B[2] * sy + C[2];
            I4 in = valid & ((e0 > 0) | ((e0 == 0) & (top_left[0] ? -1 : 0))) &
                    ((e1 > 0) | ((e1 == 0) & (top_left[1] ? -1 : 0))) &
                    ((e2 > 0) | ((e2 == 0) & (top_left[2] ? -1 : 0)));
            if (!(in[0] | in[1] | in[2] | in[3])) continue;
            auto P = [&](int j) { return p.c[j] + p.dx[j] * sx + p.dy[j] * sy; };
            F4 nx = P(0), ny = P(1), nz = P(2), tx = P(3), ty = P(4), tz = P(5);
            F4 n2 = nx * nx + ny * ny + nz * nz;
            F4 inv_n = F4{1, 1, 1, 1};
            for (int l = 0; l < 4; ++l) inv_n[l] = 1.f / std::sqrt(std::max(n2[l], 1e-30f));
            F4 hx = nx * inv_n, hy = ny * inv_n, hz = nz * inv_n;
            F4 td_ = tx * hx + ty * hy + tz * hz;
            F4 Tx = tx - td_ * hx, Ty = ty - td_ * hy, Tz = tz - td_ * hz;
            // B = cross(N, T)·w, the tangent frame (tangent.h).
            F4 Bx = w * (hy * Tz - hz * Ty), By = w * (hz * Tx - hx * Tz),
               Bz = w * (hx * Ty - hy * Tx);
            F4 gx, gy, gz;
            if constexpr (kKhr) {
                F4 sx3 = kd.x * Tx + kd.y * Bx, sy3 = kd.x * Ty + kd.y * By,
                   sz3 = kd.x * Tz + kd.y * Bz;
                for (int l = 0; l < 4; ++l) {
                    Vec3f g = stretch_to_groove(Vec3f(sx3[l], sy3[l], sz3[l]),
                                                Vec3f(hx[l], hy[l], hz[l]));
                    gx[l] = g.x, gy[l] = g.y, gz[l] = g.z;
                }
            } else {
                gx = P(6), gy = P(7), gz = P(8);
            }
            F4 vx = gx, vy = gy, vz = gz;
            if constexpr (!kGrooves) {
                for (int l = 0; l < 4; ++l) {
                    Vec3f v =
                        groove_to_stretch(Vec3f(gx[l], gy[l], gz[l]), Vec3f(hx[l], hy[l], hz[l]));
                    vx[l] = v.x, vy[l] = v.y, vz[l] = v.z;
                }
            }
            F4 dx = vx * Tx + vy * Ty + vz * Tz, dy = vx * Bx + vy * By + vz * Bz;
            F4 l2 = dx * dx + dy * dy, tl2 = Tx * Tx + Ty * Ty + Tz * Tz;
            F4 tt2 = tx * tx + ty * ty + tz * tz, gg = gx * gx + gy * gy + gz * gz;
            I4 ok = in & (n2 > 1e-20f) & (tl2 > 1e-12f * tt2) & (tl2 > 1e-30f) &
                    (l2 > 1e-12f * tl2 * gg) & (l2 > 1e-30f);
            F4 inv_l2 = 1.f / (l2 > 1e-30f ? l2 : F4{1, 1, 1, 1});
            F4 a = (dx * dx - dy * dy) * inv_l2, b = 2.f * dx * dy * inv_l2;
            F4 c2 = rot_c2 * a - rot_s2 * b, s2 = rot_s2 * a + rot_c2 * b;
            F4 st;
            if constexpr (kKhr) {
                st = F4{1, 1, 1, 1};
            } else {
                st = P(9);
                st = st < 0.f ? F4{0, 0, 0, 0} : st;
                st = st > 1.f ? F4{1, 1, 1, 1} : st;
            }
            for (int l = 0; l < 4; ++l) {
                if (!in[l]) continue;
                ++count;
                if (ok[l]) {
                    acc.a += c2[l];
                    acc.b += s2[l];
                    acc.s += st[l];
                    acc.w += 1.f;
                    continue;
                }
                Vec3f v;
                Float s;
                evaluate(m_ev, td, Vec3f(e0[l], e1[l], e2[l]) * inv_area, &v, &s);
                accumulate(acc, false, v, s);
            }
        }
        return count;
    }

    int sample_texel(const TriangleData &td, const Planes &p, const Float A[3], const Float B[3],
                     const Float C[3], const bool top_left[3], Float inv_area, int x, int y,
                     Accum &acc) const {
        if (m_ev.khr)
            return m_ev.grooves
                       ? sample_texel4<true, true>(td, p, A, B, C, top_left, inv_area, x, y, acc)
                       : sample_texel4<true, false>(td, p, A, B, C, top_left, inv_area, x, y, acc);
        return m_ev.grooves
                   ? sample_texel4<false, true>(td, p, A, B, C, top_left, inv_area, x, y, acc)
                   : sample_texel4<false, false>(td, p, A, B, C, top_left, inv_area, x, y, acc);
    }

    uint64_t bake_tile(Canvas &cv, int ox, int oy, const uint32_t *list, uint32_t count,
                       std::vector<Accum> &prim, std::vector<Accum> &fb) const {
        const int S = m_size;
        const int tw = std::min(kTile, S - ox), th = std::min(kTile, S - oy);
        prim.assign(size_t(kTile) * kTile, Accum());
        fb.assign(size_t(kTile) * kTile, Accum());
        const int k = m_o.supersample;
        const Float inv_k = 1.f / Float(k);
        const bool object = m_ev.object;
        // The vector path covers the tangent-space encodings whose field needs no
        // texture lookup per sample; object space and textured KHR go sample by sample.
        const bool vector_path = !object && !(m_ev.khr && m_ev.texture);
        uint64_t nsamples = 0;
        for (uint32_t li = 0; li < count; ++li) {
            const Placement &pl = cv.placements[list[li]];
            Vec2f q[3];
            texel_coords(pl, q);
            // Tile-relative coordinates keep the edge functions precise.
            for (Vec2f &v : q) v -= Vec2f(Float(ox), Float(oy));
            // Edge functions, touch radii and top-left rule (field/uv_raster.h).
            TriangleEdges te;
            if (!triangle_edges(q, &te)) continue;
            const Float *A = te.A, *B = te.B, *C = te.C, *R = te.R;
            const bool *top_left = te.top_left;
            const Float inv_area = te.inv_area;
            Float xmin = std::min({q[0].x, q[1].x, q[2].x}),
                  xmax = std::max({q[0].x, q[1].x, q[2].x});
            Float ymin = std::min({q[0].y, q[1].y, q[2].y}),
                  ymax = std::max({q[0].y, q[1].y, q[2].y});
            int x0 = std::max(0, int(std::floor(xmin))),
                x1 = std::min(tw - 1, int(std::floor(xmax)));
            int y0 = std::max(0, int(std::floor(ymin))),
                y1 = std::min(th - 1, int(std::floor(ymax)));
            if (x0 > x1 || y0 > y1) continue;
            TriangleData td = gather(m_ev, pl.tri);
            Planes planes;
            if (vector_path) make_planes(td, A, B, C, inv_area, &planes);
            for (int y = y0; y <= y1; ++y) {
                for (int x = x0; x <= x1; ++x) {
                    const Float cx = Float(x) + 0.5f, cy = Float(y) + 0.5f;
                    Float ec[3];
                    bool touches = true;
                    for (int e = 0; e < 3; ++e) {
                        ec[e] = A[e] * cx + B[e] * cy + C[e];
                        if (ec[e] + R[e] < 0) touches = false;
                    }
                    if (!touches) continue;
                    Accum &acc = prim[size_t(y) * kTile + size_t(x)];
                    bool any = false;
                    if (vector_path) {
                        int n = sample_texel(td, planes, A, B, C, top_left, inv_area, x, y, acc);
                        nsamples += uint64_t(n);
                        any = n > 0;
                    }
                    for (int j = 0; j < k && !vector_path; ++j) {
                        const Float sy = Float(y) + (Float(j) + 0.5f) * inv_k;
                        for (int i = 0; i < k; ++i) {
                            const Float sx = Float(x) + (Float(i) + 0.5f) * inv_k;
                            Float e0 = A[0] * sx + B[0] * sy + C[0];
                            Float e1 = A[1] * sx + B[1] * sy + C[1];
                            Float e2 = A[2] * sx + B[2] * sy + C[2];
                            if (!(e0 > 0 || (e0 == 0 && top_left[0])) ||
                                !(e1 > 0 || (e1 == 0 && top_left[1])) ||
                                !(e2 > 0 || (e2 == 0 && top_left[2])))
                                continue;
                            Vec3f b(e0 * inv_area, e1 * inv_area, e2 * inv_area);
                            Vec3f v;
                            Float s;
                            evaluate(m_ev, td, b, &v, &s);
                            accumulate(acc, object, v, s);
                            any = true;
                            ++nsamples;
                        }
                    }
                    if (any || acc.w > 0) continue;
                    // Conservative coverage: touched, no sample inside.
                    Vec3f b = nearest_point_barycentrics(q, Vec2f(cx, cy));
                    Vec3f v;
                    Float s;
                    evaluate(m_ev, td, b, &v, &s);
                    accumulate(fb[size_t(y) * kTile + size_t(x)], object, v, s);
                }
            }
        }
        for (int y = 0; y < th; ++y)
            for (int x = 0; x < tw; ++x) {
                const Accum &p = prim[size_t(y) * kTile + size_t(x)];
                const Accum &f = fb[size_t(y) * kTile + size_t(x)];
                const Accum *a = p.w > 0 ? &p : f.w > 0 ? &f : nullptr;
                if (!a) continue;
                size_t idx = size_t(oy + y) * size_t(S) + size_t(ox + x);
                resolve(*a, object, &cv.dir[idx], &cv.strength[idx]);
                cv.mask[idx] = kTexelCovered;
            }
        return nsamples;
    }

    const Evaluator &m_ev;
    const Mesh &m_mesh;
    const BakeOptions &m_o;
    int m_size;
};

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
    const int nt = (S + kTile - 1) / kTile;
    const size_t ntiles = size_t(nt) * size_t(nt);
    const size_t n = size_t(S) * size_t(S);
    std::vector<int32_t> piece(n, -1);  // piece index within its tile
    std::vector<int32_t> npieces(ntiles, 0);
    auto covered = [&](size_t i) { return cv.mask[i] == kTexelCovered; };
    tbb::parallel_for(size_t(0), ntiles, [&](size_t t) {
        const int x0 = int(t % size_t(nt)) * kTile, y0 = int(t / size_t(nt)) * kTile;
        const int x1 = std::min(S, x0 + kTile), y1 = std::min(S, y0 + kTile);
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
        return first[(size_t(i / size_t(S)) / kTile) * size_t(nt) + (i % size_t(S)) / kTile] +
               piece[i];
    };
    // Cross-border weights per tile (right and bottom borders), summed per piece pair.
    struct Edge {
        int32_t a, b;
        Float w;
    };
    std::vector<std::vector<Edge>> tile_edges(ntiles);
    tbb::parallel_for(size_t(0), ntiles, [&](size_t t) {
        const int x0 = int(t % size_t(nt)) * kTile, y0 = int(t / size_t(nt)) * kTile;
        const int x1 = std::min(S, x0 + kTile), y1 = std::min(S, y0 + kTile);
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
    Image img(S, S, nc);
    tbb::parallel_for(0, S, [&](int y) {
        for (int x = 0; x < S; ++x) {
            size_t i = size_t(y) * size_t(S) + size_t(x);
            bool has = cv.mask[i] != kTexelEmpty;
            const Vec3f &v = cv.dir[i];
            switch (enc) {
            case TangentEncoding::Khr: {
                Vec3f c = has ? encode_khr(Vec2f(v), cv.strength[i]) : Vec3f(0.5f, 0.5f, 0.f);
                img.set_rgb(x, y, c);
                break;
            }
            case TangentEncoding::Rotation:
                img.at(x, y, 0) = has ? encode_rotation(Vec2f(v)) : 0.f;
                break;
            case TangentEncoding::Object:
                img.set_rgb(x, y, has ? encode_object(v) : Vec3f(0.5f));
                break;
            }
        }
    });
    return img;
}

std::string mesh_label(const Mesh &m) { return "mesh '" + m.name + "'"; }

/// Runs f on `threads` TBB workers (0: all cores).
template <typename F>
void run_with_threads(int threads, F &&f) {
    if (threads > 0) {
        tbb::task_arena arena(threads);
        arena.execute(f);
    } else {
        f();
    }
}

/// Bakes a mesh whose field lives in a texture (DESIGN §6): the output texels are mapped
/// to the surface (field/uv_raster.h, TEXCOORD_0 at the output size), the texture field
/// is read there exactly as the renderer reads it — after a doubled-angle box filter to
/// the output size when that is smaller — and re-encoded through the frame at the point,
/// then the usual sign pass, padding and encoding.
void bake_texture_field(const Scene &scene, const Mesh &mesh, const BakeOptions &opts,
                        BakeResult *result) {
    const int S = opts.size;
    const TextureField &src = mesh.texture_field;
    const TextureField resampled =
        S < std::max(src.width, src.height)
            ? resample_texture_field(src, std::min(S, src.width), std::min(S, src.height))
            : TextureField();
    const TextureField &field = resampled.empty() ? src : resampled;
    std::vector<Vec4f> generated;
    const std::vector<Vec4f> *tangents = &mesh.tangents;
    if (mesh.tangents.size() != mesh.vertex_count()) {
        generated = generate_tangents(mesh.positions, mesh.normals, mesh.uv0, mesh.indices);
        tangents = &generated;
    }
    const Material &mat = scene.material_of(mesh);
    const KhrRotation mat_rot(mat.anisotropy_rotation);
    const Float out_rot =
        opts.relative_to_material_rotation ? mat.anisotropy_rotation : opts.rotation;
    const Float oc = std::cos(out_rot), os = -std::sin(out_rot);
    const bool object = opts.encoding == TangentEncoding::Object;
    for (int k = 0; k < field.tile_count(); ++k) {
        // A UDIM tile's texel centres: the uvs moved to the tile's corner, no wrapping.
        std::vector<Vec2f> shifted;
        if (field.udim) {
            const Vec2f origin = udim_origin(field.tile_udim(k));
            shifted.resize(mesh.uv0.size());
            for (size_t v = 0; v < shifted.size(); ++v) shifted[v] = mesh.uv0[v] - origin;
        }
        const std::vector<Vec2f> &uvs = field.udim ? shifted : mesh.uv0;
        std::vector<TexelPoint> points = map_texel_centres(uvs, mesh.indices, S, S, !field.udim);
        Canvas cv;
        cv.dir.assign(size_t(S) * size_t(S), Vec3f(0.f));
        cv.strength.assign(size_t(S) * size_t(S), 0.f);
        cv.mask.assign(size_t(S) * size_t(S), kTexelEmpty);
        tbb::parallel_for(tbb::blocked_range<size_t>(0, points.size(), 1024),
                          [&](const tbb::blocked_range<size_t> &range) {
                              for (size_t q = range.begin(); q != range.end(); ++q) {
                                  const TexelPoint &tp = points[q];
                                  const uint32_t *i = &mesh.indices[3 * size_t(tp.triangle)];
                                  const Vec3f &b = tp.bary;
                                  auto lerp3 = [&](const auto &v) {
                                      return b.x * v[i[0]] + b.y * v[i[1]] + b.z * v[i[2]];
                                  };
                                  Vec3f ns = lerp3(mesh.normals);
                                  Float nl = glm::length(ns);
                                  ns = nl > 0 ? ns / nl : Vec3f(0, 0, 1);
                                  TangentFrame f;
                                  Vec3f t = b.x * Vec3f((*tangents)[i[0]]) +
                                            b.y * Vec3f((*tangents)[i[1]]) +
                                            b.z * Vec3f((*tangents)[i[2]]);
                                  make_tangent_frame(ns, t, (*tangents)[i[0]].w, &f);
                                  Vec2f d;
                                  Float strength;
                                  if (field.udim)
                                      field.sample_tile(k, lerp3(uvs), &d, &strength);
                                  else
                                      field.sample(lerp3(mesh.uv0),
                                                   mesh.uv1.empty() ? Vec2f(0.f) : lerp3(mesh.uv1),
                                                   &d, &strength);
                                  Vec3f groove;
                                  if (!khr_direction_to_groove(d, mat_rot, f, &groove))
                                      groove = f.t;
                                  Vec3f out;
                                  if (object) {
                                      out = opts.grooves ? groove : groove_to_stretch(groove, f.n);
                                  } else {
                                      Vec2f t2 = rotate_2d(
                                          groove_to_tangent_space(groove, f, opts.grooves), oc, os);
                                      out = Vec3f(t2, 0.f);
                                  }
                                  cv.dir[tp.texel] = out;
                                  cv.strength[tp.texel] = std::clamp(strength, 0.f, 1.f);
                                  cv.mask[tp.texel] = kTexelCovered;
                              }
                          });
        result->samples += points.size();
        for (uint8_t m : cv.mask) result->covered_texels += m == kTexelCovered;
        if (opts.consistent_signs) choose_signs(cv, S);
        result->padded_texels += pad(cv, S, opts.padding);
        BakedTile tile;
        tile.udim = field.tile_udim(k);
        tile.image = encode_canvas(cv, S, opts.encoding);
        tile.mask = std::move(cv.mask);
        result->tiles.push_back(std::move(tile));
    }
}

}  // namespace

BakeResult bake_tangent_map(const Scene &scene, int mesh_index, const BakeOptions &opts) {
    auto t0 = std::chrono::steady_clock::now();
    if (mesh_index < 0 || size_t(mesh_index) >= scene.meshes.size())
        throw Error("bake: mesh index " + std::to_string(mesh_index) + " out of range (" +
                    std::to_string(scene.meshes.size()) + " meshes)");
    const Mesh &mesh = scene.meshes[size_t(mesh_index)];
    if (opts.size < 1 || opts.size > kMaxImageSide)
        throw Error("bake: size " + std::to_string(opts.size) + " must be in 1.." +
                    std::to_string(kMaxImageSide));
    if (opts.supersample < 1 || opts.supersample > 16)
        throw Error("bake: supersample " + std::to_string(opts.supersample) + " must be in 1..16");
    if (opts.padding < 0 || opts.padding > 250)
        throw Error("bake: padding " + std::to_string(opts.padding) + " must be in 0..250");
    if (mesh.uv0.empty() || mesh.uv0.size() != mesh.vertex_count())
        throw Error(mesh_label(mesh) + " has no TEXCOORD_0 (UVs); baking needs them");
    MICROSCULPT_CHECK(mesh.normals.size() == mesh.vertex_count());
    MICROSCULPT_CHECK(mesh.direction.size() == mesh.vertex_count());

    if (mesh.field_kind() == FieldKind::Texture &&
        opts.field_source == BakeFieldSource::AsRendered) {
        if (mesh.texture_field.udim && !opts.udim)
            throw Error(mesh_label(mesh) + ": its texture field has " +
                        std::to_string(mesh.texture_field.tile_count()) + " UDIM tiles (" +
                        mesh.texture_field.tile_list() +
                        "); one wrapped texture cannot hold them (bake with --udim)");
        BakeResult result;
        run_with_threads(opts.threads, [&] { bake_texture_field(scene, mesh, opts, &result); });
        result.seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        return result;
    }

    std::vector<Vec4f> generated;
    Evaluator ev;
    ev.mesh = &mesh;
    if (mesh.tangents.size() == mesh.vertex_count()) {
        ev.tangents = &mesh.tangents;
    } else {
        generated = generate_tangents(mesh.positions, mesh.normals, mesh.uv0, mesh.indices);
        ev.tangents = &generated;
    }
    ev.object = opts.encoding == TangentEncoding::Object;
    ev.grooves = opts.grooves;
    const Material &mat = scene.material_of(mesh);
    Float rot = opts.relative_to_material_rotation ? mat.anisotropy_rotation : opts.rotation;
    ev.out_c = std::cos(rot);
    ev.out_s = -std::sin(rot);
    if (opts.field_source == BakeFieldSource::AsRendered && mat.has_anisotropy &&
        mesh.field_source == FieldSource::KhrAnisotropy && !mesh.field_edited) {
        ev.khr = true;
        ev.mat_rot = KhrRotation(mat.anisotropy_rotation);
        const TextureRef &ref = mat.anisotropy_texture;
        if (ref.valid() && size_t(ref.index) < scene.textures.size()) {
            const std::vector<Vec2f> &uvs = ref.texcoord == 1 ? mesh.uv1 : mesh.uv0;
            if (uvs.size() == mesh.vertex_count()) {
                ev.texture = &scene.textures[size_t(ref.index)];
                ev.ref = ref;
                ev.tex_uvs = &uvs;
            }
        }
    }

    // Place every triangle on its canvas (UDIM tile) or on the wrapped texture.
    std::map<int, Canvas> canvases;
    bool skipped_wide = false;
    for (size_t t = 0; t < mesh.triangle_count(); ++t) {
        const Vec2f &a = mesh.uv0[mesh.indices[3 * t]], &b = mesh.uv0[mesh.indices[3 * t + 1]],
                    &c = mesh.uv0[mesh.indices[3 * t + 2]];
        if (opts.udim) {
            Vec2f cen = (a + b + c) / 3.f;
            double tu = std::floor(double(cen.x)), tv = std::floor(1.0 - double(cen.y));
            if (!(tu >= 0 && tu <= 9 && tv >= 0 && tv <= 99))
                throw Error(mesh_label(mesh) + ": triangle " + std::to_string(t) +
                            " has UVs (centroid " + std::to_string(cen.x) + ", " +
                            std::to_string(cen.y) +
                            ") outside the UDIM range 1001-1999 (u in [0,10), 1-v in "
                            "[0,100))");
            int udim = 1001 + int(tu) + 10 * int(tv);
            Canvas &cv = canvases[udim];
            cv.udim = udim;
            cv.placements.push_back({uint32_t(t), -int32_t(tu), int32_t(tv)});
        } else {
            Float umin = std::min({a.x, b.x, c.x}), umax = std::max({a.x, b.x, c.x});
            Float vmin = std::min({a.y, b.y, c.y}), vmax = std::max({a.y, b.y, c.y});
            if (!is_finite(Vec2f(umin, vmin)) || !is_finite(Vec2f(umax, vmax))) continue;
            double sx0 = std::floor(-double(umax)) + 1, sx1 = std::ceil(1.0 - umin) - 1;
            double sy0 = std::floor(-double(vmax)) + 1, sy1 = std::ceil(1.0 - vmin) - 1;
            if (sx1 - sx0 > 16 || sy1 - sy0 > 16) {
                skipped_wide = true;
                continue;
            }
            Canvas &cv = canvases[1001];
            for (double sy = sy0; sy <= sy1; ++sy)
                for (double sx = sx0; sx <= sx1; ++sx)
                    cv.placements.push_back({uint32_t(t), int32_t(sx), int32_t(sy)});
        }
    }
    if (skipped_wide)
        warning(mesh_label(mesh) +
                ": triangles spanning more than 16 texture repeats were not baked");
    if (opts.udim)
        if (const size_t n = count_udim_straddling(mesh.uv0, mesh.indices))
            warning(mesh_label(mesh) + ": " + std::to_string(n) +
                    " triangle(s) cross a UDIM tile border; each belongs to the tile of its "
                    "uv centroid only (baked and painted there), so the next tile misses its "
                    "part beyond the border");
    if (canvases.empty()) canvases[1001].udim = 1001;

    BakeResult result;
    auto run = [&] {
        for (auto &[udim, cv] : canvases) {
            Baker baker(ev, mesh, opts);
            baker.rasterize(cv);
            result.samples += baker.samples;
            for (uint8_t m : cv.mask) result.covered_texels += m == kTexelCovered;
            if (opts.consistent_signs) choose_signs(cv, opts.size);
            result.padded_texels += pad(cv, opts.size, opts.padding);
            BakedTile tile;
            tile.udim = udim;
            tile.image = encode_canvas(cv, opts.size, opts.encoding);
            tile.mask = std::move(cv.mask);
            cv = Canvas();
            result.tiles.push_back(std::move(tile));
        }
    };
    run_with_threads(opts.threads, run);
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return result;
}

Image bake_mesh_to_image(const Scene &scene, int mesh_index, const BakeOptions &opts) {
    BakeOptions o = opts;
    o.udim = false;
    BakeResult r = bake_tangent_map(scene, mesh_index, o);
    return std::move(r.tiles.front().image);
}

int find_mesh(const Scene &scene, const std::string &name) {
    for (size_t i = 0; i < scene.meshes.size(); ++i)
        if (scene.meshes[i].name == name) return int(i);
    int match = -1, count = 0;
    for (size_t i = 0; i < scene.meshes.size(); ++i) {
        const std::string &n = scene.meshes[i].name;
        size_t slash = n.rfind('/');
        if (slash != std::string::npos && n.compare(0, slash, name) == 0 && slash == name.size()) {
            match = int(i);
            ++count;
        }
    }
    if (count == 1) return match;
    std::string names;
    for (const Mesh &m : scene.meshes) names += (names.empty() ? "" : ", ") + m.name;
    throw Error((scene.path.empty() ? std::string("scene") : scene.path) + ": no mesh named '" +
                name + "'" + (count > 1 ? " (ambiguous: give the primitive, NAME/INDEX)" : "") +
                (names.empty() ? " (the scene has no meshes)" : " (meshes: " + names + ")"));
}

std::string udim_path(const std::string &path, int udim) {
    std::string ext = file_extension(path);
    std::string stem = path.substr(0, path.size() - ext.size());
    return stem + "." + std::to_string(udim) + path.substr(path.size() - ext.size());
}

std::vector<std::pair<std::string, std::string>> write_tangent_map_uncommitted(
    const std::string &path, const BakeResult &r, bool udim, const TangentMapWriteOptions &opts) {
    std::string ext = file_extension(path);
    if (ext != ".exr" && ext != ".png")
        throw Error(path + ": tangent maps are written as .exr or .png");
    if (opts.png_bits != 8 && opts.png_bits != 16)
        throw Error(path + ": PNG bit depth must be 8 or 16");
    if (!udim && r.tiles.size() != 1)
        throw Error(path + ": " + std::to_string(r.tiles.size()) +
                    " UDIM tiles need a UDIM output");
    std::vector<std::string> paths, temps;
    try {
        for (const BakedTile &t : r.tiles) {
            std::string p = udim ? udim_path(path, t.udim) : path;
            std::string tmp = make_temp_path(p);
            temps.push_back(tmp);
            paths.push_back(p);
            if (ext == ".exr") {
                write_exr(tmp, {{"", &t.image}}, opts.exr_type);
            } else {
                LdrOptions lo;
                lo.srgb = false;
                lo.bits = opts.png_bits;
                write_ldr(tmp, t.image, lo);
            }
        }
    } catch (const Error &e) {
        for (const std::string &t : temps) discard_temp_file(t);
        // The message names the temporary file; name the target instead.
        std::string msg = e.what();
        if (!temps.empty()) {
            size_t at = msg.find(temps.back());
            if (at != std::string::npos) msg.replace(at, temps.back().size(), paths.back());
        }
        throw Error(msg);
    }
    std::vector<std::pair<std::string, std::string>> out;
    for (size_t i = 0; i < temps.size(); ++i) out.emplace_back(paths[i], temps[i]);
    return out;
}

std::vector<std::string> write_tangent_map(const std::string &path, const BakeResult &r, bool udim,
                                           const TangentMapWriteOptions &opts) {
    std::vector<std::pair<std::string, std::string>> files =
        write_tangent_map_uncommitted(path, r, udim, opts);
    std::vector<std::string> paths;
    for (const auto &[target, tmp] : files) {
        commit_temp_file(tmp, target);
        paths.push_back(target);
    }
    return paths;
}

}  // namespace microsculpt
