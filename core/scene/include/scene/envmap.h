// scene/envmap.h — the importance-sampled environment map (lat-long).
//
// Mapping (DESIGN §2, identical to Mitsuba 3's `envmap` with identity to_world):
//   direction d (world, unit) → u = atan2(d.x, −d.z) / (2π) wrapped to [0,1),
//                               v = acos(d.y) / π; v = 0 is the top row (+Y).
//   The centre column (u = 0.5) looks along +Z, u = 0.25 along +X.
// `rotation` (radians) turns the map about +Y: the lookup uses R(−rotation)·d, so a
// feature at direction d0 in the unrotated map appears at R(rotation)·d0.
// `intensity` scales the radiance.
// eval(d) is the bilinear lookup between texel centres (u wraps, v clamps).
// Importance sampling: a piecewise-constant Distribution2D over the W × H texel cells;
// the weight of a cell is the average of the bilinear radiance luminance over the cell
// ([1/8, 3/4, 1/8] per axis) times sinθ at the cell centre, so the pdf is positive
// wherever eval() is. pdf(d) = p(u, v) / (2π² sinθ) per steradian. With MIS
// compensation (Karlík et al. 2019) the mean weight is subtracted first (cells clamp at
// 0; falls back to the plain table when everything would vanish); only use it together
// with BSDF sampling. The density of every cell is also kept in one flat float table, so
// pdf() (called for every escaped ray and every light sample) is a single load, stored
// beside the texel's RGB so that eval_pdf touches two cache lines (the bilinear rows).
#pragma once

#include <optional>
#include <vector>

#include "util/image.h"
#include "util/sampling.h"

namespace microsculpt {

struct EnvmapLanesInput;

struct EnvironmentSample {
    Vec3f wi;       ///< world direction toward the environment
    Color3f L;      ///< radiance arriving along −wi (scaled by intensity)
    Float pdf = 0;  ///< solid-angle density
};

class EnvironmentMap {
  public:
    /// `image` must be non-empty with finite, non-negative values (throws Error
    /// otherwise, naming `name`).
    EnvironmentMap(Image image, Float rotation = 0, Float intensity = 1,
                   bool mis_compensation = false, const std::string &name = "environment");
    /// Constant radiance everywhere (a 1×1 map).
    static EnvironmentMap constant(const Color3f &radiance);
    /// Loads through read_image (.hdr, .exr, ...). Errors name the file.
    static EnvironmentMap load(const std::string &path, Float rotation = 0, Float intensity = 1,
                               bool mis_compensation = false);

    Color3f eval(const Vec3f &d) const;
    std::optional<EnvironmentSample> sample(Vec2f u) const;
    /// sample(u), except that a direction with wi · upper <= 0 (one the caller discards:
    /// below the surface it lights) is rejected before its radiance and pdf are looked
    /// up. The samples it keeps are those of sample(u), bit for bit.
    std::optional<EnvironmentSample> sample(Vec2f u, const Vec3f &upper) const;
    Float pdf(const Vec3f &d) const;
    /// eval(d) and pdf(d) from one direction → uv conversion (bit-identical to both).
    Color3f eval_pdf(const Vec3f &d, Float *pdf) const;
    /// eval_pdf() of n directions: L[k] and pdf[k] are eval_pdf(d[k], &pdf[k]) bit for bit.
    /// Eight (AVX2) or four (SSE2) directions at a time in SIMD lanes (util/simd.h,
    /// core/scene/src/envmap_batch.cpp), so that the long dependent chains of several
    /// lookups (direction → uv, bilinear texels, pdf) run side by side; a group with a zero
    /// or non-finite direction goes through eval_pdf() instead.
    void eval_pdf(const Vec3f *d, size_t n, Color3f *L, Float *pdf) const;
    /// sample(u[k], upper[k]) for k < n into out[k], bit for bit, with the radiance and
    /// pdf lookups of the kept directions done by the batch eval_pdf. `scratch` holds
    /// working arrays between calls (any state; resized here).
    struct SampleScratch {
        std::vector<Vec3f> wi;
        std::vector<Color3f> L;
        std::vector<Float> pdf;
        std::vector<uint32_t> index;
        std::vector<Vec2f> uv;
        std::vector<Vec3f> dirs;  // uv_to_direction of each uv
        std::vector<Float> map_pdf;
        std::vector<int> rows;
    };
    void sample(const Vec2f *u, const Vec3f *upper, size_t n, std::optional<EnvironmentSample> *out,
                SampleScratch *scratch) const;

    /// Map coordinates ↔ world directions (rotation included).
    Vec2f direction_to_uv(const Vec3f &d) const;
    /// uv in [0, 1]²: its sine and cosine are util/poly_fit.h's (sincos_turn), so that the
    /// batch form below runs in SIMD lanes with the same bits.
    Vec3f uv_to_direction(Vec2f uv) const;
    /// wi[k] = uv_to_direction(uv[k]) for k < n, the same bits, in SIMD lanes.
    void uv_to_direction(const Vec2f *uv, size_t n, Vec3f *wi) const;

    const Image &image() const { return m_image; }
    Float rotation() const { return m_rotation; }
    Float intensity() const { return m_intensity; }
    /// ∫ luminance(L) dω over the sphere (for light-power heuristics).
    Float power() const { return m_power; }
    /// Whether the sampling table was built with MIS compensation (for copies and pickles).
    bool mis_compensation() const { return m_mis_compensation; }

  private:
    std::optional<EnvironmentSample> sample_impl(Vec2f u, const Vec3f *upper) const;
    Color3f eval_uv(Vec2f uv) const;
    Float pdf_uv(Vec2f uv, const Vec3f &d) const;
    /// What the lane kernels read (core/scene/src/envmap_lanes.h).
    EnvmapLanesInput lanes_input() const;

    Image m_image;
    Float m_rotation, m_intensity;
    Float m_cos_rot, m_sin_rot;
    Distribution2D m_distribution;
    /// Per texel, row-major: its RGB and m_distribution.pdf() of its cell (the same
    /// floats), so that eval and pdf of a direction read the same two cache lines.
    std::vector<Vec4f> m_texels;
    Float m_power = 0;
    bool m_mis_compensation = false;
};

}  // namespace microsculpt
