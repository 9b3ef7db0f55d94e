// core/scene/src/envmap.cpp — the lat-long environment map: validation of the image, the
// Mitsuba-compatible direction ↔ (u, v) mapping with a rotation about +Y, the bilinear
// lookup between texel centres (u wraps, v clamps), and importance sampling through a
// Distribution2D whose cells hold the exact cell average of that bilinear luminance times
// sinθ, optionally MIS-compensated (Karlík et al. 2019). sample() reports the pdf and
// radiance that pdf() and eval() return for the sampled direction, so the three always
// agree; an all-black map samples nothing and has pdf 0.
#include "scene/envmap.h"

#include <sstream>

#include "envmap_fit.h"

#include "util/error.h"
#include "util/image_io.h"
#include "util/poly_fit.h"

namespace microsculpt {

namespace {

/// Weights of texels i−1, i, i+1 in the average of the texel-centred bilinear interpolant
/// over cell i (per axis).
constexpr Float kSideWeight = 0.125f, kCentreWeight = 0.75f;

/// Largest texel value: 2^31 texels of 1e20 still sum to a finite float (FLT_MAX would
/// overflow the filter and the sampling distribution).
constexpr Float kMaxRadiance = 1e20f;

std::string texel_message(const std::string &name, int x, int y, const char *what) {
    std::ostringstream s;
    s << name << ": texel (" << x << ", " << y << ") " << what;
    return s.str();
}

void validate(const Image &image, Float rotation, Float intensity, const std::string &name) {
    if (image.empty() || image.width() <= 0 || image.height() <= 0)
        throw Error(name + ": environment image is empty");
    const int used = image.channels() >= 3 ? 3 : 1;
    for (int y = 0; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x)
            for (int c = 0; c < used; ++c) {
                Float v = image.at(x, y, c);
                if (!std::isfinite(v)) throw Error(texel_message(name, x, y, "is not finite"));
                if (v < 0) throw Error(texel_message(name, x, y, "is negative"));
                if (v > kMaxRadiance)
                    throw Error(texel_message(name, x, y,
                                              "exceeds 1e20, the largest "
                                              "radiance accepted"));
            }
    if (!std::isfinite(rotation)) throw Error(name + ": rotation is not finite");
    if (!std::isfinite(intensity) || intensity < 0)
        throw Error(name + ": intensity must be finite and non-negative");
}

}  // namespace

EnvironmentMap::EnvironmentMap(Image image, Float rotation, Float intensity, bool mis_compensation,
                               const std::string &name)
    : m_image(std::move(image)),
      m_rotation(rotation),
      m_intensity(intensity),
      m_mis_compensation(mis_compensation) {
    validate(m_image, rotation, intensity, name);
    m_cos_rot = std::cos(rotation);
    m_sin_rot = std::sin(rotation);

    const int w = m_image.width(), h = m_image.height();
    std::vector<Float> lum(size_t(w) * h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) lum[size_t(y) * w + x] = luminance(m_image.rgb(x, y));

    // Power: piecewise-constant texels over the exact solid angle of each texel row.
    double power = 0;
    for (int y = 0; y < h; ++y) {
        double row = 0;
        for (int x = 0; x < w; ++x) row += lum[size_t(y) * w + x];
        double solid_angle =
            2.0 * M_PI / w * (std::cos(M_PI * y / h) - std::cos(M_PI * (y + 1) / h));
        power += row * solid_angle;
    }
    m_power = Float(power * intensity);

    // Cell average of the bilinear luminance: [1/8, 3/4, 1/8] per axis, u wraps, v clamps.
    std::vector<Float> horizontal(lum.size());
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const Float *row = &lum[size_t(y) * w];
            horizontal[size_t(y) * w + x] = kCentreWeight * row[x] +
                                            kSideWeight * row[(x + w - 1) % w] +
                                            kSideWeight * row[(x + 1) % w];
        }
    std::vector<Float> average(lum.size()), sin_theta(h);
    for (int y = 0; y < h; ++y) {
        sin_theta[y] = std::sin(kPi * (y + 0.5f) / h);
        const Float *up = &horizontal[size_t(std::max(y - 1, 0)) * w];
        const Float *mid = &horizontal[size_t(y) * w];
        const Float *down = &horizontal[size_t(std::min(y + 1, h - 1)) * w];
        for (int x = 0; x < w; ++x)
            average[size_t(y) * w + x] = kCentreWeight * mid[x] + kSideWeight * (up[x] + down[x]);
    }

    std::vector<Float> weights(lum.size());
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            weights[size_t(y) * w + x] = average[size_t(y) * w + x] * sin_theta[y];

    if (mis_compensation) {
        // Subtract the solid-angle mean of the luminance (the Karlík et al. compensation
        // in the direction domain), then weight by sinθ again.
        double num = 0, den = 0;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                num += double(average[size_t(y) * w + x]) * sin_theta[y];
                den += sin_theta[y];
            }
        Float mean = Float(num / den);
        std::vector<Float> compensated(lum.size());
        bool any = false;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                Float excess = average[size_t(y) * w + x] - mean;
                Float c = std::max(excess, Float(0)) * sin_theta[y];
                compensated[size_t(y) * w + x] = c;
                any = any || c > 0;
            }
        if (any) weights = std::move(compensated);
    }
    m_distribution = Distribution2D(weights, w, h);
    m_texels.resize(size_t(w) * h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            m_texels[size_t(y) * w + x] =
                Vec4f(m_image.rgb(x, y), m_distribution.pdf(Vec2f((Float(x) + 0.5f) / Float(w),
                                                                  (Float(y) + 0.5f) / Float(h))));
}

EnvironmentMap EnvironmentMap::constant(const Color3f &radiance) {
    Image image(1, 1, 3);
    image.set_rgb(0, 0, radiance);
    return EnvironmentMap(std::move(image), 0, 1, false, "constant environment");
}

EnvironmentMap EnvironmentMap::load(const std::string &path, Float rotation, Float intensity,
                                    bool mis_compensation) {
    return EnvironmentMap(read_image(path), rotation, intensity, mis_compensation, path);
}

Vec2f EnvironmentMap::direction_to_uv(const Vec3f &d) const {
    // Undo the rotation: R(−rotation)·d.
    Vec3f l(m_cos_rot * d.x - m_sin_rot * d.z, d.y, m_sin_rot * d.x + m_cos_rot * d.z);
    Float u = envmap_fit::fast_atan2(l.x, -l.z) * kInv2Pi;
    u -= std::floor(u);
    if (!(u < 1)) u = 0;
    Float v = envmap_fit::fast_acos(l.y) * kInvPi;
    return Vec2f(u, std::clamp(v, Float(0), Float(1)));
}

Vec3f EnvironmentMap::uv_to_direction(Vec2f uv) const {
    // φ = 2π·u and θ = π·v = 2π·(v/2), with the polynomials the batch form shares.
    Float sin_phi, cos_phi, sin_theta, cos_theta;
    poly_fit::sincos_turn(uv.x, &sin_phi, &cos_phi);
    poly_fit::sincos_turn(0.5f * uv.y, &sin_theta, &cos_theta);
    Vec3f l(sin_theta * sin_phi, cos_theta, -sin_theta * cos_phi);
    // Apply the rotation: R(rotation)·l.
    return Vec3f(m_cos_rot * l.x + m_sin_rot * l.z, l.y, -m_sin_rot * l.x + m_cos_rot * l.z);
}

Color3f EnvironmentMap::eval(const Vec3f &d) const { return eval_uv(direction_to_uv(d)); }

Color3f EnvironmentMap::eval_uv(Vec2f uv) const {
    const int w = m_image.width(), h = m_image.height();
    Float x = uv.x * w - 0.5f, y = uv.y * h - 0.5f;
    Float xf = std::floor(x), yf = std::floor(y);
    Float tx = x - xf, ty = y - yf;
    int x0 = int(xf), y0 = int(yf);
    int x1 = x0 + 1, y1 = y0 + 1;
    // u is in [0,1), so x0 is in [−1, w − 1] and x1 in [0, w]: wrap without divisions.
    x0 = x0 < 0 ? x0 + w : (x0 >= w ? x0 - w : x0);
    x1 = x1 >= w ? x1 - w : (x1 < 0 ? x1 + w : x1);
    y0 = std::clamp(y0, 0, h - 1);
    y1 = std::clamp(y1, 0, h - 1);
    auto rgb = [&](int x, int y) {
        const Vec4f &t = m_texels[size_t(y) * w + x];
        return Color3f(t.x, t.y, t.z);
    };
    Color3f top = (1 - tx) * rgb(x0, y0) + tx * rgb(x1, y0);
    Color3f bottom = (1 - tx) * rgb(x0, y1) + tx * rgb(x1, y1);
    return m_intensity * ((1 - ty) * top + ty * bottom);
}

Float EnvironmentMap::pdf(const Vec3f &d) const {
    if (m_distribution.integral() == 0) return 0;
    return pdf_uv(direction_to_uv(d), d);
}

Float EnvironmentMap::pdf_uv(Vec2f uv, const Vec3f &d) const {
    Float sin_theta = std::sqrt(d.x * d.x + d.z * d.z);
    if (sin_theta == 0) return 0;
    // The cell of uv exactly as Distribution2D::pdf finds it (0 outside [0,1)²).
    if (!(uv.x >= 0 && uv.x < 1 && uv.y >= 0 && uv.y < 1)) return 0;
    const int w = m_image.width(), h = m_image.height();
    const int x = std::min(int(double(uv.x) * double(w)), w - 1);
    const int y = std::min(int(double(uv.y) * double(h)), h - 1);
    return m_texels[size_t(y) * w + x].w / (2.f * kPi * kPi * sin_theta);
}

Color3f EnvironmentMap::eval_pdf(const Vec3f &d, Float *pdf) const {
    Vec2f uv = direction_to_uv(d);
    *pdf = m_distribution.integral() == 0 ? 0.f : pdf_uv(uv, d);
    return eval_uv(uv);
}

std::optional<EnvironmentSample> EnvironmentMap::sample(Vec2f u) const {
    return sample_impl(u, nullptr);
}

std::optional<EnvironmentSample> EnvironmentMap::sample(Vec2f u, const Vec3f &upper) const {
    return sample_impl(u, &upper);
}

void EnvironmentMap::sample(const Vec2f *u, const Vec3f *upper, size_t n,
                            std::optional<EnvironmentSample> *out, SampleScratch *scratch) const {
    // The steps of sample_impl: the table samples of all (staged with prefetches), uv →
    // direction per sample, then the lookups of every kept direction at once, then
    // sample_impl's final checks.
    scratch->wi.clear();
    scratch->index.clear();
    for (size_t k = 0; k < n; ++k) out[k].reset();
    if (m_distribution.integral() == 0) return;
    scratch->uv.resize(n);
    scratch->map_pdf.resize(n);
    scratch->rows.resize(n);
    m_distribution.sample(u, n, scratch->uv.data(), scratch->map_pdf.data(), scratch->rows.data());
    scratch->dirs.resize(n);
    uv_to_direction(scratch->uv.data(), n, scratch->dirs.data());
    for (size_t k = 0; k < n; ++k) {
        if (scratch->map_pdf[k] == 0) continue;
        const Vec3f &wi = scratch->dirs[k];
        if (!(glm::dot(wi, upper[k]) > 0)) continue;
        scratch->wi.push_back(wi);
        scratch->index.push_back(uint32_t(k));
    }
    const size_t m = scratch->wi.size();
    scratch->L.resize(m);
    scratch->pdf.resize(m);
    eval_pdf(scratch->wi.data(), m, scratch->L.data(), scratch->pdf.data());
    for (size_t j = 0; j < m; ++j) {
        const Float pdf = scratch->pdf[j];
        if (!(pdf > 0) || !std::isfinite(pdf)) continue;
        out[scratch->index[j]] = EnvironmentSample{scratch->wi[j], scratch->L[j], pdf};
    }
}

std::optional<EnvironmentSample> EnvironmentMap::sample_impl(Vec2f u, const Vec3f *upper) const {
    if (m_distribution.integral() == 0) return std::nullopt;
    Float map_pdf;
    Vec2f uv = m_distribution.sample(u, &map_pdf);
    if (map_pdf == 0) return std::nullopt;
    EnvironmentSample s;
    s.wi = uv_to_direction(uv);
    if (upper && !(glm::dot(s.wi, *upper) > 0)) return std::nullopt;
    // L and pdf from the direction's own uv (not the sampled one), so that they equal
    // eval(wi) and pdf(wi) exactly, as MIS needs.
    s.L = eval_pdf(s.wi, &s.pdf);
    if (!(s.pdf > 0) || !std::isfinite(s.pdf)) return std::nullopt;
    return s;
}

}  // namespace microsculpt
