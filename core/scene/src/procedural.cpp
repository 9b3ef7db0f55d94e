// core/scene/src/procedural.cpp — the procedural meshes (UV sphere, disc, torus, plane) used by the
// demo scene, the tests and the benchmarks. Each generator lays out a (u, v) grid whose
// seam vertices are duplicated (u = 0 and u = 1 carry the same position, bit for bit),
// collapses poles and the disc centre into one vertex per segment (so every fan triangle
// gets its own UV and none has zero area), and writes analytic normals, tangents
// (T = ∂p/∂u made orthogonal to N, w = sign(cross(N, T)·(−∂p/∂v)) as tangent.h defines it)
// and the UvTangent field (direction = T, strength 1, loaded_* copies).
#include "scene/procedural.h"

#include <string>

#include "field/line_field.h"
#include "util/error.h"

namespace microsculpt {

namespace {

/// Analytic frame of a surface point: unit normal plus the (unnormalised) derivatives of
/// the position with respect to the stored u and v.
struct SurfacePoint {
    Vec3f p, n, dpdu, dpdv;
    Vec2f uv;
};

/// The first axis of coordinate_system(n), for a surface point where ∂p/∂u vanishes.
Vec3f fallback_tangent(const Vec3f &n) {
    Vec3f t, b;
    coordinate_system(n, &t, &b);
    return t;
}

/// Tangent of an analytic surface point: ∂p/∂u made orthogonal to n, handedness from ∂p/∂v.
Vec4f analytic_tangent(const SurfacePoint &s) {
    Vec3f t;
    if (!project_to_tangent_plane(s.dpdu, s.n, &t)) t = fallback_tangent(s.n);
    Float w = glm::dot(glm::cross(s.n, t), s.dpdv) > 0 ? -1.f : 1.f;
    return Vec4f(t, w);
}

/// Appends one vertex and returns its index.
uint32_t add_vertex(Mesh &mesh, const SurfacePoint &s) {
    uint32_t index = uint32_t(mesh.positions.size());
    mesh.positions.push_back(s.p);
    mesh.normals.push_back(s.n);
    mesh.uv0.push_back(s.uv);
    mesh.tangents.push_back(analytic_tangent(s));
    return index;
}

void add_triangle(Mesh &mesh, uint32_t a, uint32_t b, uint32_t c) {
    mesh.indices.push_back(a);
    mesh.indices.push_back(b);
    mesh.indices.push_back(c);
}

/// Two triangles of a grid cell. v00 is the corner (u, v), v01 the corner one step along
/// u, v10 one step along v. Every generator parametrises its surface so that
/// cross(∂p/∂v, ∂p/∂u) points along the normal, which makes this order counter-clockwise
/// seen from the front.
void add_quad(Mesh &mesh, uint32_t v00, uint32_t v01, uint32_t v10, uint32_t v11) {
    add_triangle(mesh, v00, v10, v01);
    add_triangle(mesh, v01, v10, v11);
}

/// The field of a freshly generated mesh, as if loaded with source UvTangent.
void finish_mesh(Mesh &mesh, const char *name) {
    mesh.name = name;
    mesh.direction.resize(mesh.positions.size());
    for (size_t i = 0; i < mesh.positions.size(); ++i) {
        Vec3f t(mesh.tangents[i]);
        if (!project_to_tangent_plane(t, mesh.normals[i], &mesh.direction[i]))
            mesh.direction[i] = fallback_tangent(mesh.normals[i]);
    }
    mesh.strength.assign(mesh.positions.size(), 1.f);
    mesh.field_source = FieldSource::UvTangent;
    mesh.loaded_direction = mesh.direction;
    mesh.loaded_strength = mesh.strength;
    mesh.field_edited = false;
    mesh.had_normals = true;
    mesh.had_tangents = true;
}

/// cos and sin of 2π·k/n, exact (1, 0) for k ≡ 0 mod n so that seam copies coincide.
Vec2f unit_circle(int k, int n) {
    if (k % n == 0) return Vec2f(1.f, 0.f);
    double a = 2.0 * 3.14159265358979323846 * double(k) / double(n);
    return Vec2f(Float(std::cos(a)), Float(std::sin(a)));
}

/// cos and sin of 2π·x for a fractional x (pole and centre vertices).
Vec2f unit_circle(double x) {
    double a = 2.0 * 3.14159265358979323846 * x;
    return Vec2f(Float(std::cos(a)), Float(std::sin(a)));
}

}  // namespace

// Sphere: θ = π v from +Y, φ = 2π u, p = r (sinθ cosφ, cosθ, −sinθ sinφ): u turns
// counter-clockwise about +Y seen from above, so that seen from outside u increases to
// the right and v downwards.
Mesh make_uv_sphere(Float radius, int rings, int segments) {
    MICROSCULPT_CHECK(radius > 0 && rings >= 2 && segments >= 3);
    Mesh mesh;
    const double pi = 3.14159265358979323846;
    auto point = [&](double theta, Vec2f cs, Float u, Float v) {
        Float st = Float(std::sin(theta)), ct = Float(std::cos(theta));
        SurfacePoint s;
        s.n = Vec3f(st * cs.x, ct, -st * cs.y);
        s.p = radius * s.n;
        // ∂p/∂u without its sinθ factor, so that it stays defined at the poles.
        s.dpdu = Vec3f(-cs.y, 0.f, -cs.x);
        s.dpdv = Vec3f(ct * cs.x, -st, -ct * cs.y);
        s.uv = Vec2f(u, v);
        return s;
    };
    // North pole: one vertex per segment, at the segment's centre u.
    std::vector<uint32_t> north(segments), south(segments);
    for (int j = 0; j < segments; ++j) {
        double uc = (j + 0.5) / segments;
        SurfacePoint s = point(0.0, unit_circle(uc), Float(uc), 0.f);
        s.n = Vec3f(0.f, 1.f, 0.f);
        s.p = Vec3f(0.f, radius, 0.f);
        north[j] = add_vertex(mesh, s);
    }
    // Interior rings 1 .. rings−1, segments + 1 vertices each (seam duplicated).
    std::vector<uint32_t> grid(size_t(rings + 1) * (segments + 1), 0);
    auto at = [&](int i, int j) -> uint32_t & { return grid[size_t(i) * (segments + 1) + j]; };
    for (int i = 1; i < rings; ++i) {
        double theta = pi * double(i) / rings;
        for (int j = 0; j <= segments; ++j)
            at(i, j) = add_vertex(mesh, point(theta, unit_circle(j, segments), Float(j) / segments,
                                              Float(i) / rings));
    }
    for (int j = 0; j < segments; ++j) {
        double uc = (j + 0.5) / segments;
        SurfacePoint s = point(pi, unit_circle(uc), Float(uc), 1.f);
        s.n = Vec3f(0.f, -1.f, 0.f);
        s.p = Vec3f(0.f, -radius, 0.f);
        south[j] = add_vertex(mesh, s);
    }
    // Pole fans (one proper triangle per segment), then the quads between rings.
    for (int j = 0; j < segments; ++j) add_triangle(mesh, north[j], at(1, j), at(1, j + 1));
    for (int i = 1; i + 1 < rings; ++i)
        for (int j = 0; j < segments; ++j)
            add_quad(mesh, at(i, j), at(i, j + 1), at(i + 1, j), at(i + 1, j + 1));
    for (int j = 0; j < segments; ++j)
        add_triangle(mesh, at(rings - 1, j), south[j], at(rings - 1, j + 1));
    finish_mesh(mesh, "sphere");
    return mesh;
}

// Disc: ρ = r v, φ = 2π u, p = (ρ cosφ, 0, −ρ sinφ), normal +Y; the centre has one
// vertex per segment so that its fan triangles carry the right u.
Mesh make_disc(Float radius, int rings, int segments) {
    MICROSCULPT_CHECK(radius > 0 && rings >= 1 && segments >= 3);
    Mesh mesh;
    auto point = [&](Float rho, Vec2f cs, Float u, Float v) {
        SurfacePoint s;
        s.p = Vec3f(rho * cs.x, 0.f, -rho * cs.y);
        s.n = Vec3f(0.f, 1.f, 0.f);
        s.dpdu = Vec3f(-cs.y, 0.f, -cs.x);  // without its ρ factor (defined at the centre)
        s.dpdv = Vec3f(cs.x, 0.f, -cs.y);
        s.uv = Vec2f(u, v);
        return s;
    };
    std::vector<uint32_t> centre(segments);
    for (int j = 0; j < segments; ++j) {
        double uc = (j + 0.5) / segments;
        centre[j] = add_vertex(mesh, point(0.f, unit_circle(uc), Float(uc), 0.f));
    }
    std::vector<uint32_t> grid(size_t(rings + 1) * (segments + 1), 0);
    auto at = [&](int i, int j) -> uint32_t & { return grid[size_t(i) * (segments + 1) + j]; };
    for (int i = 1; i <= rings; ++i) {
        Float v = Float(i) / rings;
        for (int j = 0; j <= segments; ++j)
            at(i, j) = add_vertex(
                mesh, point(radius * v, unit_circle(j, segments), Float(j) / segments, v));
    }
    for (int j = 0; j < segments; ++j) add_triangle(mesh, centre[j], at(1, j), at(1, j + 1));
    for (int i = 1; i < rings; ++i)
        for (int j = 0; j < segments; ++j)
            add_quad(mesh, at(i, j), at(i, j + 1), at(i + 1, j), at(i + 1, j + 1));
    finish_mesh(mesh, "disc");
    return mesh;
}

// Torus: φ = 2π u about +Y, ψ = 2π v around the tube starting at the outer equator and
// going down first (so v runs downwards on the outside, like the sphere):
// p = ((R + r cosψ) cosφ, −r sinψ, −(R + r cosψ) sinφ).
Mesh make_torus(Float major_radius, Float minor_radius, int major_segments, int minor_segments) {
    MICROSCULPT_CHECK(major_radius > minor_radius && minor_radius > 0 && major_segments >= 3 &&
                      minor_segments >= 3);
    Mesh mesh;
    const int nu = major_segments, nv = minor_segments;
    std::vector<uint32_t> grid(size_t(nu + 1) * (nv + 1));
    for (int k = 0; k <= nv; ++k) {
        Vec2f tube = unit_circle(k, nv);  // (cosψ, sinψ)
        for (int j = 0; j <= nu; ++j) {
            Vec2f cs = unit_circle(j, nu);  // (cosφ, sinφ)
            Float ring = major_radius + minor_radius * tube.x;
            SurfacePoint s;
            s.p = Vec3f(ring * cs.x, -minor_radius * tube.y, -ring * cs.y);
            s.n = Vec3f(tube.x * cs.x, -tube.y, -tube.x * cs.y);
            s.dpdu = Vec3f(-cs.y, 0.f, -cs.x);
            s.dpdv = Vec3f(-tube.y * cs.x, -tube.x, tube.y * cs.y);
            s.uv = Vec2f(Float(j) / nu, Float(k) / nv);
            grid[size_t(k) * (nu + 1) + j] = add_vertex(mesh, s);
        }
    }
    auto at = [&](int k, int j) { return grid[size_t(k) * (nu + 1) + j]; };
    for (int k = 0; k < nv; ++k)
        for (int j = 0; j < nu; ++j)
            add_quad(mesh, at(k, j), at(k, j + 1), at(k + 1, j), at(k + 1, j + 1));
    finish_mesh(mesh, "torus");
    return mesh;
}

// Plane: x = size (u − ½), z = size (v − ½), normal +Y; seen from above with −Z up, u runs
// right and v down, as an image would.
Mesh make_plane(Float size, int n) {
    MICROSCULPT_CHECK(size > 0 && n >= 1);
    Mesh mesh;
    std::vector<uint32_t> grid(size_t(n + 1) * (n + 1));
    for (int i = 0; i <= n; ++i) {
        for (int j = 0; j <= n; ++j) {
            SurfacePoint s;
            s.uv = Vec2f(Float(j) / n, Float(i) / n);
            s.p = Vec3f(size * (s.uv.x - 0.5f), 0.f, size * (s.uv.y - 0.5f));
            s.n = Vec3f(0.f, 1.f, 0.f);
            s.dpdu = Vec3f(1.f, 0.f, 0.f);
            s.dpdv = Vec3f(0.f, 0.f, 1.f);
            grid[size_t(i) * (n + 1) + j] = add_vertex(mesh, s);
        }
    }
    auto at = [&](int i, int j) { return grid[size_t(i) * (n + 1) + j]; };
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            add_quad(mesh, at(i, j), at(i, j + 1), at(i + 1, j), at(i + 1, j + 1));
    finish_mesh(mesh, "plane");
    return mesh;
}

Scene make_anisotropic_sphere_scene(int rings) {
    Scene s;
    s.meshes.push_back(make_uv_sphere(1.f, rings, 2 * rings));
    s.meshes[0].material = 0;
    Material m;
    m.name = "brushed silver";
    m.base_color_factor = Vec4f(0.95f, 0.93f, 0.88f, 1.f);
    m.metallic_factor = 1.f;
    m.roughness_factor = 0.35f;
    m.has_anisotropy = true;
    m.anisotropy_strength = 0.8f;
    s.materials.push_back(m);
    s.instances.push_back(Instance{0, Mat4f(1.f), -1});
    return s;
}

}  // namespace microsculpt
