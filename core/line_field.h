// core/line_field.h — the line-field operations of the brush engine (DESIGN §3, §5).
//
// Directions are GROOVE directions u (unit, in the tangent plane of the vertex normal n)
// and form a line field: u ≡ −u. All operations below are sign-independent:
//  - blend_direction turns u toward a target on the DOUBLED angle: with θ the signed
//    angle from u to the target's line (θ ∈ [−π/2, π/2], the shorter way round), the
//    result is u turned by w·θ about n, i.e. the doubled angle 2θ is interpolated along
//    the shorter arc of the doubled-angle circle. w ≥ 1 gives the target's line exactly,
//    w ≤ 0 leaves u unchanged.
//  - ideal_direction gives u* = normalize(n × h), the groove that makes a highlight
//    appear where the half vector is h (Lu, Koenderink, Kappers 2000); it is undefined
//    where h ∥ n, and the current direction is kept there.
//  - line_field_average is the doubled-angle mean of several directions in the tangent
//    plane of n: the principal axis of Σ w_j (P u_j)(P u_j)ᵀ with P the projection onto the
//    plane. It minimises Σ w_j (1 − (u·u_j)²) over unit u in the plane, which is why a
//    Gauss–Seidel sweep toward it never raises the Dirichlet energy below.
//  - MeshTopology welds vertices that glTF split at UV or normal seams (same position up
//    to a tolerance relative to the bounding-box diagonal) and gives the welded 1-ring of
//    each weld group, so that edits and averages never open a seam in the field.
//  - dirichlet_energy is E = Σ over welded edges (i, j) of 1 − (u_i·u_j)², with u the
//    direction of each group's representative: 0 for a parallel field, sin² of the angle
//    per edge otherwise (a quarter of |e^{2iθ_i} − e^{2iθ_j}|², the doubled-angle form).
#pragma once

#include <cstdint>
#include <vector>

#include "core/math.h"
#include "core/mesh.h"

namespace microsculpt {

/// u turned toward the line of `target` by the fraction w of the doubled angle (see
/// above), in the tangent plane of unit n. u is first projected onto that plane; when
/// the target is (nearly) parallel to n, u is returned unchanged.
Vec3f blend_direction(const Vec3f &u, const Vec3f &target, const Vec3f &n, Float w);

/// u* = normalize(n × h). Returns false (and leaves *out alone) where h ∥ n.
bool ideal_direction(const Vec3f &n, const Vec3f &h, Vec3f *out);
/// u* = normalize(n × h), or `current` where h ∥ n.
Vec3f ideal_direction(const Vec3f &n, const Vec3f &h, const Vec3f &current);

/// The line turned by 90° about n: n × u (the direction that hides u's highlight).
inline Vec3f rotate_90(const Vec3f &u, const Vec3f &n) { return glm::cross(n, u); }

/// Doubled-angle weighted mean of `count` directions in the tangent plane of unit n; the
/// result's sign is chosen to agree with `ref`. Returns false when the mean is undefined
/// (no weight, or directions that cancel, e.g. two perpendicular lines of equal weight).
bool line_field_average(const Vec3f *dirs, const Float *weights, size_t count,
                        const Vec3f &n, const Vec3f &ref, Vec3f *out);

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
