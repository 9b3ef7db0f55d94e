// core/field/src/texel_samples.cpp — texel centres → surface samples (texel_samples.h): the
// mapping of every tile, then one surface point per mapped texel, in parallel.
#include "field/texel_samples.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "field/uv_raster.h"
#include "util/error.h"

namespace microsculpt {

TexelSamples map_texel_samples(const SurfaceMesh &mesh, const TextureField &tf,
                               const NormalMapRef *normal_map) {
    const Vec2f *raw = tf.mapping.texcoord == 1 ? mesh.uv1 : mesh.uv0;
    MICROSCULPT_CHECK(!tf.empty() && raw);
    std::vector<Vec2f> uvs(mesh.vertex_count);
    for (size_t i = 0; i < uvs.size(); ++i) uvs[i] = tf.mapping.transform(raw[i]);
    const std::vector<uint32_t> indices(mesh.indices, mesh.indices + 3 * mesh.triangle_count);
    std::vector<TexelPoint> points;
    std::vector<uint16_t> point_tile;
    if (!tf.udim) {
        points = map_texel_centres(uvs, indices, tf.width, tf.height,
                                   tf.wrap_s == WrapMode::Repeat && tf.wrap_t == WrapMode::Repeat);
        point_tile.assign(points.size(), 0);
    } else {
        // Each UDIM tile on its own: the uvs moved to the tile's corner, no wrapping.
        for (int k = 0; k < tf.tile_count(); ++k) {
            std::vector<TexelPoint> tp = map_texel_centres(tile_local_uvs(uvs, tf.tile_udim(k)),
                                                           indices, tf.width, tf.height, false);
            points.insert(points.end(), tp.begin(), tp.end());
            point_tile.resize(points.size(), uint16_t(k));
        }
    }
    const std::vector<uint32_t> charts = triangle_charts(indices, mesh.vertex_count);
    TexelSamples ts;
    const size_t n = points.size();
    ts.texel.resize(n);
    ts.tile = std::move(point_tile);
    ts.chart.resize(n);
    ts.p.resize(n);
    ts.frame.resize(n);
    ts.uv0.resize(n);
    ts.uv1.resize(n);
    ts.of_texel.assign(tf.texel_count() * size_t(tf.tile_count()), -1);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1024),
                      [&](const tbb::blocked_range<size_t> &range) {
                          for (size_t k = range.begin(); k != range.end(); ++k) {
                              const TexelPoint &tp = points[k];
                              const SurfacePoint sp =
                                  surface_point(mesh, tp.triangle, tp.bary, nullptr, normal_map);
                              ts.texel[k] = tp.texel;
                              ts.chart[k] = charts[tp.triangle];
                              ts.p[k] = sp.p;
                              ts.frame[k] = sp.frame;
                              ts.uv0[k] = sp.uv0;
                              ts.uv1[k] = sp.uv1;
                          }
                      });
    for (size_t k = 0; k < n; ++k)
        ts.of_texel[size_t(ts.tile[k]) * tf.texel_count() + ts.texel[k]] = int32_t(k);
    return ts;
}

}  // namespace microsculpt
