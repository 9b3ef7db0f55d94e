// scene/mesh_topology.h — seam welding and the welded 1-rings of a mesh (DESIGN §3).
//
//  - MeshTopology welds vertices that glTF split at UV or normal seams (same position up
//    to a tolerance relative to the bounding-box diagonal) and gives the welded 1-ring of
//    each weld group, so that edits and averages never open a seam in the field.
//  - dirichlet_energy is E = Σ over welded edges (i, j) of 1 − (u_i·u_j)², with u the
//    direction of each group's representative: 0 for a parallel field, sin² of the angle
//    per edge otherwise (a quarter of |e^{2iθ_i} − e^{2iθ_j}|², the doubled-angle form).
#pragma once

#include <cstdint>
#include <vector>

#include "scene/mesh.h"
#include "util/math.h"

namespace microsculpt {

/// Seam welding and welded 1-rings of one mesh (local space).
class MeshTopology {
  public:
    /// Welds vertices closer than `relative_tolerance` × the bounding-box diagonal.
    explicit MeshTopology(const Mesh &mesh, Float relative_tolerance = 1e-5f);

    size_t vertex_count() const { return m_rep.size(); }
    /// The smallest vertex index of v's weld group.
    uint32_t representative(uint32_t v) const { return m_rep[v]; }
    bool is_representative(uint32_t v) const { return m_rep[v] == v; }
    /// The weld groups' representatives, ascending.
    const std::vector<uint32_t> &representatives() const { return m_reps; }
    /// All vertices of the group of representative r (r first, then ascending).
    const uint32_t *copies_begin(uint32_t r) const {
        return m_copies.data() + m_copy_start[m_group[r]];
    }
    const uint32_t *copies_end(uint32_t r) const {
        return m_copies.data() + m_copy_start[m_group[r] + 1];
    }
    size_t copy_count(uint32_t r) const { return size_t(copies_end(r) - copies_begin(r)); }

    /// Builds the welded 1-rings from the mesh's triangles (the mesh this topology was
    /// made from); does nothing when they exist. Not thread-safe.
    void build_rings(const Mesh &mesh);
    bool has_rings() const { return !m_ring_start.empty(); }
    /// Neighbour representatives of representative r (ascending, no duplicates).
    const uint32_t *ring_begin(uint32_t r) const {
        return m_ring.data() + m_ring_start[m_group[r]];
    }
    const uint32_t *ring_end(uint32_t r) const {
        return m_ring.data() + m_ring_start[m_group[r] + 1];
    }
    /// Number of distinct welded edges.
    size_t edge_count() const { return m_ring.size() / 2; }

  private:
    std::vector<uint32_t> m_rep;         // vertex → representative
    std::vector<uint32_t> m_group;       // representative → group index (others: unused)
    std::vector<uint32_t> m_reps;        // group → representative
    std::vector<uint32_t> m_copy_start;  // group → first copy (CSR)
    std::vector<uint32_t> m_copies;
    std::vector<uint32_t> m_ring_start;  // group → first neighbour (CSR)
    std::vector<uint32_t> m_ring;
};

/// The 1-ring line-field average at representative r of mesh (its neighbours' current
/// directions, equal weights, in the tangent plane of r's normal, sign of r's direction).
/// Needs topo.build_rings(mesh). Returns false when undefined (see line_field_average).
bool ring_average(const Mesh &mesh, const MeshTopology &topo, uint32_t r, Vec3f *out);

/// E = Σ over welded edges of 1 − (u_i·u_j)² (see above). Builds the rings if needed.
double dirichlet_energy(const Mesh &mesh, MeshTopology &topo);

}  // namespace microsculpt
