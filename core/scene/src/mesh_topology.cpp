// core/scene/src/mesh_topology.cpp — seam welding by position with a spatial hash,
// welded 1-rings in CSR form and the line-field Dirichlet energy (mesh_topology.h).
#include "scene/mesh_topology.h"

#include <algorithm>
#include <unordered_map>

#include "field/line_field.h"

namespace microsculpt {

MeshTopology::MeshTopology(const Mesh &mesh, Float relative_tolerance) {
    const size_t n = mesh.vertex_count();
    m_rep.resize(n);
    for (size_t v = 0; v < n; ++v) m_rep[v] = uint32_t(v);
    Bounds3f bounds = mesh.bounds();
    Float diag = bounds.empty() ? 0.f : glm::length(bounds.diagonal());
    Float tol = relative_tolerance * diag;
    if (n > 1 && tol > 0 && std::isfinite(tol)) {
        // Spatial hash with cells 16× the tolerance: a vertex looks into a neighbouring
        // cell only when it lies within the tolerance of that cell's face, so most vertices
        // visit one cell. Vertices are processed in index order and take the smallest
        // representative among earlier vertices within the tolerance.
        Float cell = std::max(16.f * tol, diag / Float(1 << 20));
        Float inv = 1.f / cell, near = tol * inv;
        const Float tol2 = tol * tol;
        std::unordered_map<uint64_t, uint32_t> head;
        head.reserve(n);
        const uint32_t kNone = ~0u;
        std::vector<uint32_t> next(n, kNone);
        auto key = [](int64_t x, int64_t y, int64_t z) {
            return uint64_t(x) | (uint64_t(y) << 21) | (uint64_t(z) << 42);
        };
        for (size_t v = 0; v < n; ++v) {
            Vec3f q = (mesh.positions[v] - bounds.min) * inv;
            int64_t c[3];
            int lo[3], hi[3];
            for (int k = 0; k < 3; ++k) {
                Float f = std::floor(q[k]);
                c[k] = int64_t(f);
                Float frac = q[k] - f;
                lo[k] = (frac < near && c[k] > 0) ? -1 : 0;
                hi[k] = frac > 1.f - near ? 1 : 0;
            }
            uint32_t best = uint32_t(v);
            for (int dz = lo[2]; dz <= hi[2]; ++dz)
                for (int dy = lo[1]; dy <= hi[1]; ++dy)
                    for (int dx = lo[0]; dx <= hi[0]; ++dx) {
                        auto it = head.find(key(c[0] + dx, c[1] + dy, c[2] + dz));
                        if (it == head.end()) continue;
                        for (uint32_t w = it->second; w != kNone; w = next[w]) {
                            Vec3f d = mesh.positions[w] - mesh.positions[v];
                            if (glm::dot(d, d) <= tol2) best = std::min(best, m_rep[w]);
                        }
                    }
            m_rep[v] = best;
            auto [it, inserted] = head.emplace(key(c[0], c[1], c[2]), uint32_t(v));
            if (!inserted) {
                next[v] = it->second;
                it->second = uint32_t(v);
            }
        }
    }
    // Groups in representative order; copies ascending, the representative first.
    m_group.assign(n, 0);
    for (size_t v = 0; v < n; ++v)
        if (m_rep[v] == v) {
            m_group[v] = uint32_t(m_reps.size());
            m_reps.push_back(uint32_t(v));
        }
    m_copy_start.assign(m_reps.size() + 1, 0);
    for (size_t v = 0; v < n; ++v) ++m_copy_start[m_group[m_rep[v]] + 1];
    for (size_t g = 0; g < m_reps.size(); ++g) m_copy_start[g + 1] += m_copy_start[g];
    m_copies.resize(n);
    std::vector<uint32_t> fill(m_copy_start.begin(), m_copy_start.end() - 1);
    for (size_t v = 0; v < n; ++v) m_copies[fill[m_group[m_rep[v]]]++] = uint32_t(v);
}

void MeshTopology::build_rings(const Mesh &mesh) {
    if (has_rings()) return;
    std::vector<uint64_t> pairs;
    pairs.reserve(mesh.indices.size() * 2);
    auto add = [&](uint32_t a, uint32_t b) {
        if (a == b) return;
        pairs.push_back((uint64_t(m_group[a]) << 32) | b);
        pairs.push_back((uint64_t(m_group[b]) << 32) | a);
    };
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        uint32_t a = m_rep[mesh.indices[t]], b = m_rep[mesh.indices[t + 1]],
                 c = m_rep[mesh.indices[t + 2]];
        add(a, b);
        add(b, c);
        add(c, a);
    }
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
    m_ring_start.assign(m_reps.size() + 1, 0);
    m_ring.resize(pairs.size());
    for (size_t i = 0; i < pairs.size(); ++i) {
        ++m_ring_start[(pairs[i] >> 32) + 1];
        m_ring[i] = uint32_t(pairs[i] & 0xffffffffu);
    }
    for (size_t g = 0; g < m_reps.size(); ++g) m_ring_start[g + 1] += m_ring_start[g];
}

bool ring_average(const Mesh &mesh, const MeshTopology &topo, uint32_t r, Vec3f *out) {
    DoubledAngleSum sum(mesh.normals[r], mesh.direction[r]);
    for (const uint32_t *p = topo.ring_begin(r); p != topo.ring_end(r); ++p)
        sum.add(mesh.direction[*p], 1.0);
    return sum.result(out);
}

double dirichlet_energy(const Mesh &mesh, MeshTopology &topo) {
    topo.build_rings(mesh);
    double e = 0;
    for (uint32_t r : topo.representatives())
        for (const uint32_t *p = topo.ring_begin(r); p != topo.ring_end(r); ++p)
            if (*p > r) {
                double d = glm::dot(mesh.direction[r], mesh.direction[*p]);
                e += 1.0 - d * d;
            }
    return e;
}

}  // namespace microsculpt
