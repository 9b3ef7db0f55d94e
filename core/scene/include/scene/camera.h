// scene/camera.h — the perspective pinhole camera.
//
// A camera is a look-at (eye, target, up) plus the vertical field of view `yfov`
// (radians). The image plane is `width × height` pixels with pixel (0,0) at the TOP-LEFT
// and pixel centres at +0.5 (DESIGN §2); the horizontal extent follows from the aspect
// ratio width/height. glTF cameras (the node looks down its −Z, +Y up) are converted to
// this form at load.
#pragma once

#include <string>

#include "util/math.h"
#include "util/ray.h"

namespace microsculpt {

/// A camera's basis precomputed for one image size: generate_ray without the per-ray
/// normalisations (what the renderer uses per tile).
struct CameraFrame {
    Vec3f eye, right, up, forward;
    Float scale_x = 1, scale_y = 1;  ///< tan(yfov/2)·aspect and tan(yfov/2)
    Float inv_width = 1, inv_height = 1;
    Ray generate_ray(Vec2f film) const {
        Float sx = (2.f * film.x * inv_width - 1.f) * scale_x;
        Float sy = (1.f - 2.f * film.y * inv_height) * scale_y;
        Ray ray;
        ray.o = eye;
        ray.d = glm::normalize(forward + sx * right + sy * up);
        return ray;
    }
};

struct Camera {
    std::string name;
    Vec3f eye{0, 0, 3}, target{0, 0, 0}, up{0, 1, 0};
    Float yfov = radians(40.f);

    static Camera look_at(const Vec3f &eye, const Vec3f &target, const Vec3f &up, Float yfov);
    /// The camera placed at the origin of `to_world` looking down its −Z with +Y up.
    static Camera from_matrix(const Mat4f &to_world, Float yfov, const std::string &name = "");

    /// The precomputed basis for a width × height image.
    CameraFrame frame(int width, int height) const;
    /// Primary ray through film position `film` (pixels, (0,0) top-left corner of the
    /// image); the direction is unit.
    Ray generate_ray(Vec2f film, int width, int height) const;
    /// Projects a world point to film coordinates (pixels). Returns false when the point
    /// is behind the eye. *depth receives the distance along the viewing axis.
    /// (CameraProjection(*this, width, height).project: one mapping.)
    bool project(const Vec3f &p, int width, int height, Vec2f *film, Float *depth) const;

    /// The camera basis: right, up and forward (unit, right-handed: right × up = −forward).
    void basis(Vec3f *right, Vec3f *true_up, Vec3f *forward) const;

    /// Why this camera cannot make finite rays, or "" when it can: eye and target
    /// finite and within ±kMaxCameraCoordinate, distinct, a finite unit basis, and
    /// 0 < yfov < π. Every camera made from input (glTF nodes, --lookat) is checked.
    std::string problem() const;
    /// Throws Error("<what>: <problem>") when problem() is not empty.
    void validate(const std::string &what) const;
};

/// How a view sees the world (the brush's views, DESIGN §5): the film position of a world
/// point, in pixels with the top-left origin and y down, and the eye it is seen from. The
/// pinhole camera is CameraProjection; tests may pass an orthographic one.
class ViewProjection {
  public:
    virtual ~ViewProjection() = default;
    virtual int width() const = 0;
    virtual int height() const = 0;
    /// Film position (pixels, top-left origin) and depth of p; false when p is behind.
    virtual bool project(const Vec3f &p, Vec2f *film, Float *depth) const = 0;
    /// The eye p is seen from: visibility is tested on the segment eye_point(p) → p and
    /// wo = normalize(eye_point(p) − p). A pinhole returns its eye.
    virtual Vec3f eye_point(const Vec3f &p) const = 0;
};

/// The pinhole projection of a Camera at width × height, its basis computed once: the one
/// owner of the mapping Camera::project gives (the inverse of the renderer's primary rays).
class CameraProjection final : public ViewProjection {
  public:
    CameraProjection(const Camera &camera, int width, int height);
    int width() const override { return m_width; }
    int height() const override { return m_height; }
    /// (Inline, so that a caller holding a CameraProjection — the brush projects every
    /// sample of a view — gets it devirtualised.)
    bool project(const Vec3f &p, Vec2f *film, Float *depth) const override {
        Vec3f d = p - m_eye;
        Float z = glm::dot(d, m_forward);
        if (!(z > 0)) return false;
        Float sx = glm::dot(d, m_right) / (z * m_tan_half * m_aspect);
        Float sy = glm::dot(d, m_up) / (z * m_tan_half);
        *film = Vec2f((sx + 1.f) * 0.5f * Float(m_width), (1.f - sy) * 0.5f * Float(m_height));
        if (depth) *depth = z;
        return true;
    }
    Vec3f eye_point(const Vec3f &) const override { return m_eye; }
    /// The same mapping, bit for bit (the brush keeps a view's sample grid while its
    /// camera stays the same).
    bool operator==(const CameraProjection &o) const {
        return m_eye == o.m_eye && m_right == o.m_right && m_up == o.m_up &&
               m_forward == o.m_forward && m_tan_half == o.m_tan_half && m_aspect == o.m_aspect &&
               m_width == o.m_width && m_height == o.m_height;
    }

  private:
    Vec3f m_eye, m_right, m_up, m_forward;
    Float m_tan_half, m_aspect;
    int m_width, m_height;
};

/// Largest |coordinate| of a camera's eye or target: Embree refuses ray origins beyond
/// about 1.8e18, and float positions that large cannot resolve a scene anyway.
constexpr Float kMaxCameraCoordinate = 1e15f;

/// A camera framing a bounding box from the +Z side, slightly above (the default view).
Camera frame_bounds(const Vec3f &bmin, const Vec3f &bmax, Float yfov = radians(40.f));

}  // namespace microsculpt
