// core/scene/src/camera.cpp — the pinhole camera: its basis, rays (unprojection) and its one
// projection, CameraProjection (pixel (0,0) top-left).
#include "scene/camera.h"

#include <sstream>

#include "util/error.h"

namespace microsculpt {

Camera Camera::look_at(const Vec3f &eye, const Vec3f &target, const Vec3f &up, Float yfov) {
    Camera c;
    c.eye = eye;
    c.target = target;
    c.up = up;
    c.yfov = yfov;
    return c;
}

Camera Camera::from_matrix(const Mat4f &to_world, Float yfov, const std::string &name) {
    Vec3f eye(to_world[3]);
    Vec3f forward = -glm::normalize(Vec3f(to_world[2]));
    Vec3f up = glm::normalize(Vec3f(to_world[1]));
    Camera c = look_at(eye, eye + forward, up, yfov);
    c.name = name;
    return c;
}

void Camera::basis(Vec3f *right, Vec3f *true_up, Vec3f *forward) const {
    Vec3f f = glm::normalize(target - eye);
    Vec3f r = glm::cross(f, up);
    if (!(glm::dot(r, r) > 1e-12f)) {
        // up parallel to the view direction: pick any perpendicular.
        Vec3f b2;
        coordinate_system(f, &r, &b2);
    }
    r = glm::normalize(r);
    *right = r;
    *true_up = glm::cross(r, f);
    *forward = f;
}

std::string Camera::problem() const {
    auto within = [](const Vec3f &v) {
        for (int k = 0; k < 3; ++k)
            if (!(std::fabs(v[k]) <= kMaxCameraCoordinate)) return false;
        return true;
    };
    std::ostringstream why;
    if (!is_finite(eye) || !is_finite(target) || !is_finite(up))
        return "eye, target and up must be finite";
    if (!within(eye) || !within(target)) {
        why << "eye and target must lie within +-" << kMaxCameraCoordinate << " of the origin";
        return why.str();
    }
    Vec3f d = target - eye;
    if (!(glm::dot(d, d) > 0) || !std::isfinite(glm::dot(d, d)))
        return "eye and target coincide (no view direction)";
    if (!(glm::dot(up, up) > 0)) return "the up vector is zero";
    if (!(yfov > 0 && yfov < kPi)) {
        why << "vertical field of view " << yfov << " rad is not in (0, pi)";
        return why.str();
    }
    Vec3f r, u, f;
    basis(&r, &u, &f);
    for (const Vec3f &v : {r, u, f})
        if (!is_finite(v) || std::fabs(glm::length(v) - 1.f) > 1e-3f)
            return "the camera basis is degenerate";
    return "";
}

void Camera::validate(const std::string &what) const {
    std::string why = problem();
    if (!why.empty()) throw Error(what + ": " + why);
}

CameraFrame Camera::frame(int width, int height) const {
    CameraFrame cf;
    cf.eye = eye;
    basis(&cf.right, &cf.up, &cf.forward);
    Float tan_half = std::tan(0.5f * yfov);
    cf.scale_x = tan_half * Float(width) / Float(height);
    cf.scale_y = tan_half;
    cf.inv_width = 1.f / Float(width);
    cf.inv_height = 1.f / Float(height);
    return cf;
}

Ray Camera::generate_ray(Vec2f film, int width, int height) const {
    // Normalised device coordinates: x right, y up, in [−1, 1].
    return frame(width, height).generate_ray(film);
}

bool Camera::project(const Vec3f &p, int width, int height, Vec2f *film, Float *depth) const {
    return CameraProjection(*this, width, height).project(p, film, depth);
}

CameraProjection::CameraProjection(const Camera &camera, int width, int height)
    : m_eye(camera.eye), m_width(width), m_height(height) {
    camera.basis(&m_right, &m_up, &m_forward);
    m_tan_half = std::tan(0.5f * camera.yfov);
    m_aspect = Float(width) / Float(height);
}

Camera frame_bounds(const Vec3f &bmin, const Vec3f &bmax, Float yfov) {
    Vec3f c = 0.5f * (bmin + bmax);
    Float radius = std::max(0.5f * glm::length(bmax - bmin), 1e-3f);
    Float dist = radius / std::sin(0.5f * yfov) * 1.05f;
    Vec3f dir = glm::normalize(Vec3f(0.f, 0.35f, 1.f));
    return Camera::look_at(c + dist * dir, c, Vec3f(0, 1, 0), yfov);
}

}  // namespace microsculpt
