// tracer/src/field_lines.cpp — the field overlay: one primary ray per grid cell centre, the
// groove at the hit projected to the screen, and antialiased segments with a dark halo
// rasterised into a premultiplied RGBA image; render_field_lines() and
// composite_field_lines() of tracer/render.h.
#include "field_lines.h"

#include <algorithm>
#include <cmath>

#include "prepared_scene_impl.h"
#include "render/interaction.h"
#include "tracer/render.h"
#include "util/error.h"

namespace microsculpt {

namespace {

/// How far a segment's pixels reach from its centre: half its length plus the halo.
Float reach(int spacing) { return 0.5f * kFieldLineLength * Float(spacing) + 2.f; }

/// Distance from q to the segment c ± h·d.
Float distance_to_segment(Vec2f q, Vec2f c, Vec2f d, Float h) {
    Vec2f r = q - c;
    Float t = std::clamp(glm::dot(r, d), -h, h);
    return glm::length(r - t * d);
}

}  // namespace

std::vector<FieldLineSegment> field_line_segments(const PreparedScene &prepared,
                                                  const Camera &camera, int width, int height,
                                                  int spacing, const CropWindow &crop_in) {
    const PreparedScene::Impl &p = prepared.impl();
    const Scene &scene = *p.scene;
    const std::vector<InstanceGeometry> &geometry = p.geometry;
    const EmbreeScene &bvh = *p.bvh;
    if (spacing < 2)
        throw Error("field spacing must be >= 2 pixels, got " + std::to_string(spacing));
    CropWindow crop = crop_in.x1 < 0 ? CropWindow{0, 0, width, height} : crop_in;
    const int cells_x = (width + spacing - 1) / spacing;
    const int cells_y = (height + spacing - 1) / spacing;
    const Float r = reach(spacing), s = Float(spacing);

    // The cells whose centre lies in the frame and whose segment can touch the crop.
    std::vector<RayQuery> rays;
    std::vector<Vec2i> cells;
    const CameraFrame frame = camera.frame(width, height);
    for (int j = 0; j < cells_y; ++j)
        for (int i = 0; i < cells_x; ++i) {
            Vec2f c((Float(i) + 0.5f) * s, (Float(j) + 0.5f) * s);
            if (!(c.x < Float(width) && c.y < Float(height))) continue;
            if (c.x + r < Float(crop.x0) || c.x - r > Float(crop.x1) || c.y + r < Float(crop.y0) ||
                c.y - r > Float(crop.y1))
                continue;
            Ray ray = frame.generate_ray(c);
            RayQuery q;
            q.o = ray.o;
            q.d = ray.d;
            rays.push_back(q);
            cells.push_back(Vec2i(i, j));
        }
    if (!rays.empty()) bvh.intersect(rays.data(), rays.size(), true);

    std::vector<FieldLineSegment> out;
    for (size_t k = 0; k < rays.size(); ++k) {
        const RayQuery &q = rays[k];
        if (!q.hit()) continue;
        SurfaceInteraction si;
        compute_interaction(scene, geometry[size_t(q.instance)], q.primitive, q.b1, q.b2, q.d, &si);
        if (!(si.anisotropy_strength > 0)) continue;
        // The groove's screen direction: central difference of the projection.
        Vec2f f0, fa, fb;
        Float depth;
        if (!camera.project(si.p, width, height, &f0, &depth)) continue;
        const Float eps = 1e-3f * depth;
        if (!camera.project(si.p + eps * si.groove, width, height, &fa, nullptr) ||
            !camera.project(si.p - eps * si.groove, width, height, &fb, nullptr))
            continue;
        Vec2f d = fa - fb;
        Float len = glm::length(d);
        // End-on (the groove along the view ray): no direction to draw. The threshold is
        // a 1e-4 fraction of the image a unit-length groove at this depth would span.
        if (!(len > 1e-4f * 2.f * eps * Float(height) / depth) || !is_finite(d)) continue;
        FieldLineSegment seg;
        seg.cell_x = cells[k].x;
        seg.cell_y = cells[k].y;
        seg.centre = Vec2f((Float(seg.cell_x) + 0.5f) * s, (Float(seg.cell_y) + 0.5f) * s);
        seg.direction = d / len;
        out.push_back(seg);
    }
    return out;
}

Image draw_field_lines(const std::vector<FieldLineSegment> &segments, int spacing,
                       const CropWindow &crop) {
    const int w = crop.x1 - crop.x0, h = crop.y1 - crop.y0;
    Image img(std::max(w, 0), std::max(h, 0), 4);
    const Float half = 0.5f * kFieldLineLength * Float(spacing), r = reach(spacing);
    for (const FieldLineSegment &seg : segments) {
        int x0 = std::max(crop.x0, int(std::floor(seg.centre.x - r)));
        int x1 = std::min(crop.x1 - 1, int(std::floor(seg.centre.x + r)));
        int y0 = std::max(crop.y0, int(std::floor(seg.centre.y - r)));
        int y1 = std::min(crop.y1 - 1, int(std::floor(seg.centre.y + r)));
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) {
                Float d = distance_to_segment(Vec2f(Float(x) + 0.5f, Float(y) + 0.5f), seg.centre,
                                              seg.direction, half);
                Float core = std::clamp(1.f - d, 0.f, 1.f);
                Float halo = kFieldLineHaloOpacity * std::clamp(2.f - d, 0.f, 1.f);
                Float a = core + (1.f - core) * halo;  // core over halo
                if (!(a > 0)) continue;
                int ix = x - crop.x0, iy = y - crop.y0;
                // Segments of different cells may meet (small spacings): keep the most
                // opaque, so the result does not depend on the drawing order.
                if (a <= img.at(ix, iy, 3)) continue;
                for (int c = 0; c < 3; ++c) img.at(ix, iy, c) = kFieldLineColour[c] * core;
                img.at(ix, iy, 3) = a;
            }
    }
    return img;
}

Image render_field_lines(const PreparedScene &scene, const Camera &camera,
                         const RenderOptions &opts) {
    const CropWindow window =
        tile_grid(opts, opts.tile_size).window;  // checks opts as render() does
    return draw_field_lines(field_line_segments(scene, camera, opts.width, opts.height,
                                                opts.field_line_spacing, window),
                            opts.field_line_spacing, window);
}

Image composite_field_lines(const Image &image, const Image &overlay, Float exposure) {
    if (image.width() != overlay.width() || image.height() != overlay.height() ||
        overlay.channels() != 4 || image.channels() < 3)
        throw Error("composite_field_lines: the overlay must be RGBA of the image's size");
    const Float scale = std::exp2(exposure);
    Image out(image.width(), image.height(), 3);
    for (int y = 0; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x) {
            Color3f base = image.rgb(x, y) * scale;
            base = is_finite(base) ? glm::clamp(base, Color3f(0.f), Color3f(1.f)) : Color3f(0.f);
            Float a = overlay.at(x, y, 3);
            Color3f line(overlay.at(x, y, 0), overlay.at(x, y, 1), overlay.at(x, y, 2));
            out.set_rgb(x, y, line + (1.f - a) * base);
        }
    return out;
}

}  // namespace microsculpt
