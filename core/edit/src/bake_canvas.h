// core/edit/src/bake_canvas.h — the baker's private pieces (edit/tangent_map.h), shared by its
// files: the canvas of one output tile, the field evaluation at a sample (bake_eval.cpp), the
// supersampled coverage of a canvas (bake_raster.cpp), the texel passes — signs, padding,
// encoding (bake_passes.cpp).
//
// A canvas texel holds the direction to write — tangent-space (x, y, 0) with the rotation the
// texture is meant for already undone, or object-space — its strength and its mask state
// (kTexelEmpty, kTexelCovered, padding ring kTexelCovered + r). Its directions are lines until
// the sign pass chooses their signs.
#pragma once

#include <cstdint>
#include <vector>

#include "edit/tangent_map.h"
#include "field/surface_point.h"
#include "field/uv_raster.h"

namespace microsculpt {

/// One output tile (a UDIM tile, or the single wrapped texture) while baking.
struct Canvas {
    int udim = 1001;
    std::vector<UvPlacement> placements;
    std::vector<Vec3f> dir;  ///< per texel direction (sign chosen later)
    std::vector<Float> strength;
    std::vector<uint8_t> mask;
    /// Empty texels of a size × size tile.
    void clear(int size);
};

// ---- the field at a sample (bake_eval.cpp) -------------------------------------------------

/// Per-mesh constants of the field evaluation.
struct Evaluator {
    const Mesh *mesh = nullptr;
    SurfaceMesh surface;  ///< the mesh's arrays with the tangents baked against
    bool object = false;
    bool grooves = false;
    KhrRotation out_rot;  ///< the rotation the texture is meant for (undone when writing)
    // Unedited KHR data evaluated from the material (AsRendered).
    bool khr = false;
    const Texture *texture = nullptr;
    TextureRef ref;
    KhrRotation mat_rot;  ///< the material's anisotropyRotation
};

/// One triangle's vertex data, gathered once per (triangle, bin).
struct TriangleData {
    SurfaceTriangle tri;  ///< vertices and geometric normal (field/surface_point.h)
    Vec3f n[3], t[3], u[3];
    Float s[3];
    Float w;
    Vec2f tuv[3];  ///< uvs of the anisotropy texture's texcoord set (khr with a texture)
};
/// The triangle's data for the evaluation (per triangle and bin, so inline).
inline TriangleData gather(const Evaluator &ev, uint32_t triangle) {
    const Mesh &m = *ev.mesh;
    const SurfaceMesh &sm = ev.surface;
    TriangleData d;
    d.tri = surface_triangle(sm, triangle);
    const Vec2f *tex_uvs = ev.texture ? (ev.ref.texcoord == 1 ? sm.uv1 : sm.uv0) : nullptr;
    for (int k = 0; k < 3; ++k) {
        const uint32_t v = d.tri.v[k];
        d.n[k] = sm.normals[v];
        d.t[k] = Vec3f(sm.tangents[v]);
        d.u[k] = m.direction[v];
        d.s[k] = m.strength.empty() ? 1.f : m.strength[v];
        d.tuv[k] = tex_uvs ? tex_uvs[v] : Vec2f(0.f);
    }
    d.w = sm.tangents[d.tri.v[0]].w;
    return d;
}

/// The value written for barycentrics b of triangle d: tangent-space direction (x, y, 0)
/// or object-space direction, and the strength multiplier. The field at the surface point of
/// field/surface_point.h (no view, no normal map: the frame a KHR texture is expressed in),
/// with its fallback groove where the field has none.
void evaluate(const Evaluator &ev, const TriangleData &d, const Vec3f &b, Vec3f *out,
              Float *strength);

/// Line-field accumulator of one texel: doubled-angle sum (a, b) in tangent space, or a
/// sign-aligned sum (a, b, c) in object space; strength sum; sample count.
struct Accum {
    Float a = 0, b = 0, c = 0, s = 0, w = 0;
};

inline void accumulate(Accum &acc, bool object, const Vec3f &v, Float strength) {
    if (object) {
        Vec3f x = v;
        if (acc.a * x.x + acc.b * x.y + acc.c * x.z < 0) x = -x;
        acc.a += x.x;
        acc.b += x.y;
        acc.c += x.z;
    } else {
        const Vec2f d = doubled_angle(Vec2f(v));
        acc.a += d.x;
        acc.b += d.y;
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
        Vec2f d(1.f, 0.f);
        half_angle(Vec2f(acc.a, acc.b), &d);
        *v = Vec3f(d, 0.f);
    }
}

// ---- coverage (bake_raster.cpp) --------------------------------------------------------------

/// Rasterises the canvas's placements (uv set TEXCOORD_0 of ev.mesh) with k×k samples per
/// texel (field/uv_raster.h bins and rules): every covered texel gets the line-field mean of
/// its samples, a texel touched without a sample inside the mean of the nearest points of the
/// triangles that touch it. Returns the number of samples taken.
uint64_t rasterize_canvas(const Evaluator &ev, const BakeOptions &opts, Canvas &cv);

// ---- texel passes (bake_passes.cpp) --------------------------------------------------------

/// Flips texel directions so that neighbours agree (DESIGN §6; see tangent_map.h).
void choose_signs(Canvas &cv, int size);
/// Dilates the charts by `rings` texels; returns the number of texels filled.
uint64_t pad(Canvas &cv, int size, int rings);
/// The image of a canvas in encoding `enc` (neutral texels where it is empty).
Image encode_canvas(const Canvas &cv, int size, TangentEncoding enc);

}  // namespace microsculpt
