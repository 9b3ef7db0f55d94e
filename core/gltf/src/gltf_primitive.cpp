// core/gltf/src/gltf_primitive.cpp — one glTF primitive's attributes, indices, triangles,
// normals and tangents as a Mesh (gltf_primitive.h).
#include "gltf_primitive.h"

#include <algorithm>
#include <cmath>

#include "field/line_field.h"
#include "field/tangent.h"
#include "util/error.h"

namespace microsculpt {

namespace {

constexpr int kModeTriangles = 4, kModeStrip = 5, kModeFan = 6;

class PrimitiveConverter {
  public:
    PrimitiveConverter(const std::string &path, const tinygltf::Model &model,
                       const AccessorReader &reader)
        : m_path(path), m_model(model), m_reader(reader) {}

    /// Reads attribute `name` of a primitive as `nc`-vectors, checking its count against
    /// the vertex count (0: this is POSITION) and that every value is finite.
    template <typename V>
    bool read_attribute(const tinygltf::Primitive &prim, const std::string &name, int type,
                        const std::string &label, size_t vertex_count, std::vector<V> *out) const {
        auto it = prim.attributes.find(name);
        if (it == prim.attributes.end()) return false;
        std::string what = label + ": attribute " + name;
        std::vector<float> raw = m_reader.read_floats(it->second, type, what);
        const size_t nc = sizeof(V) / sizeof(float);
        size_t count = raw.size() / nc;
        if (vertex_count > 0 && count != vertex_count)
            fail(what + " has " + std::to_string(count) + " elements but POSITION has " +
                 std::to_string(vertex_count));
        out->resize(count);
        for (size_t i = 0; i < count; ++i) {
            V v;
            for (size_t c = 0; c < nc; ++c) {
                float f = raw[i * nc + c];
                if (!std::isfinite(f))
                    fail(what + ": non-finite value (" +
                         std::string(std::isnan(f) ? "NaN" : "Inf") + ") at vertex " +
                         std::to_string(i));
                v[int(c)] = f;
            }
            (*out)[i] = v;
        }
        return true;
    }

    bool convert(int mesh_index, int prim_index, Mesh *out, PrimitiveFieldAttributes *field) {
        const tinygltf::Mesh &gmesh = m_model.meshes[size_t(mesh_index)];
        const tinygltf::Primitive &prim = gmesh.primitives[size_t(prim_index)];
        std::string mesh_name =
            gmesh.name.empty() ? "mesh" + std::to_string(mesh_index) : gmesh.name;
        std::string label = "mesh '" + mesh_name + "' primitive " + std::to_string(prim_index);
        int mode = prim.mode < 0 ? kModeTriangles : prim.mode;
        if (mode != kModeTriangles && mode != kModeStrip && mode != kModeFan) {
            warning(m_path + ": " + label + ": mode " + std::to_string(mode) +
                    " (points or lines) is not supported; skipped");
            return false;
        }
        Mesh &m = *out;
        m.name = mesh_name + "/" + std::to_string(prim_index);
        m.gltf_mesh = mesh_index;
        m.gltf_primitive = prim_index;
        if (prim.material >= 0 && size_t(prim.material) >= m_model.materials.size())
            fail(label + ": material " + std::to_string(prim.material) + " out of range (" +
                 std::to_string(m_model.materials.size()) + " materials)");
        m.material = prim.material;

        // Attributes.
        if (!read_attribute(prim, "POSITION", TINYGLTF_TYPE_VEC3, label, 0, &m.positions)) {
            warning(m_path + ": " + label + " has no POSITION; skipped");
            return false;
        }
        size_t nv = m.positions.size();
        if (nv == 0) {
            warning(m_path + ": " + label + " has no vertices; skipped");
            return false;
        }
        m.had_normals = read_attribute(prim, "NORMAL", TINYGLTF_TYPE_VEC3, label, nv, &m.normals);
        read_attribute(prim, "TEXCOORD_0", TINYGLTF_TYPE_VEC2, label, nv, &m.uv0);
        read_attribute(prim, "TEXCOORD_1", TINYGLTF_TYPE_VEC2, label, nv, &m.uv1);
        std::vector<Vec4f> file_tangents;
        bool has_tangents =
            read_attribute(prim, "TANGENT", TINYGLTF_TYPE_VEC4, label, nv, &file_tangents);
        field->has_direction = read_attribute(prim, "_MICROSCULPT_DIRECTION", TINYGLTF_TYPE_VEC3,
                                              label, nv, &field->direction);
        field->has_strength = read_attribute(prim, "_MICROSCULPT_STRENGTH", TINYGLTF_TYPE_SCALAR,
                                             label, nv, &field->strength);

        // Indices: read or generated, then strips and fans become triangle lists.
        std::vector<uint32_t> idx;
        if (prim.indices >= 0) {
            idx = m_reader.read_indices(prim.indices, label + ": indices");
            for (uint32_t i : idx)
                if (i >= nv)
                    fail(label + ": index " + std::to_string(i) + " out of range (" +
                         std::to_string(nv) + " vertices)");
        } else {
            idx.resize(nv);
            for (size_t i = 0; i < nv; ++i) idx[i] = uint32_t(i);
        }
        // What real exports carry is skipped and counted: one warning per primitive
        // (DESIGN §4).
        size_t trailing = 0, degenerate = 0;
        if (mode == kModeTriangles) {
            trailing = idx.size() % 3;
            idx.resize(idx.size() - trailing);
            m.indices = std::move(idx);
        } else {
            // glTF §3.7.2.1: strip triangle i = (i, i+1+i%2, i+2−i%2); fan = (i+1, i+2,
            // 0). Triangles with repeated indices are the usual strip stitching: dropped.
            for (size_t i = 0; i + 2 < idx.size(); ++i) {
                uint32_t a, b, c;
                if (mode == kModeStrip) {
                    a = idx[i];
                    b = idx[i + 1 + i % 2];
                    c = idx[i + 2 - i % 2];
                } else {
                    a = idx[i + 1];
                    b = idx[i + 2];
                    c = idx[0];
                }
                if (a == b || b == c || a == c) continue;
                m.indices.insert(m.indices.end(), {a, b, c});
            }
        }
        // Zero-area triangles (repeated indices or an exactly zero cross product).
        size_t kept = 0;
        for (size_t t = 0; t < m.indices.size() / 3; ++t) {
            uint32_t a = m.indices[3 * t], b = m.indices[3 * t + 1], c = m.indices[3 * t + 2];
            Vec3f n = glm::cross(m.positions[b] - m.positions[a], m.positions[c] - m.positions[a]);
            if (a == b || b == c || a == c || (n.x == 0 && n.y == 0 && n.z == 0)) {
                ++degenerate;
                continue;
            }
            std::copy_n(&m.indices[3 * t], 3, &m.indices[3 * kept++]);
        }
        m.indices.resize(3 * kept);
        if (trailing || degenerate) {
            std::string what;
            if (degenerate)
                what = std::to_string(degenerate) + " degenerate (zero-area) triangle" +
                       (degenerate == 1 ? "" : "s");
            if (trailing)
                what += (what.empty() ? "" : " and ") + std::to_string(trailing) +
                        " trailing index" + (trailing == 1 ? "" : "es") +
                        " (the index count is not a multiple of 3)";
            warning(m_path + ": " + label + ": skipped " + what);
        }
        if (m.indices.empty()) {
            warning(m_path + ": " + label + " has no triangles; skipped");
            return false;
        }

        // Normals: normalised; computed when absent; zero ones take the face normal.
        if (!m.had_normals) {
            warning(m_path + ": " + label + " has no normals; computed from geometry");
            m.normals = compute_vertex_normals(m.positions, m.indices);
        } else {
            std::vector<Vec3f> computed;
            for (size_t i = 0; i < nv; ++i) {
                Vec3f &n = m.normals[i];
                Float len2 = glm::dot(n, n);
                if (len2 > 1e-24f && std::isfinite(len2)) {
                    n *= 1.f / std::sqrt(len2);
                    continue;
                }
                if (computed.empty()) computed = compute_vertex_normals(m.positions, m.indices);
                n = computed[i];
            }
        }

        // Tangents: the file's (unit, Gram–Schmidt against N, w = ±1), else from UVs.
        if (has_tangents) {
            m.tangents.resize(nv);
            for (size_t i = 0; i < nv; ++i) {
                Vec3f t;
                Float w = file_tangents[i].w < 0 ? -1.f : 1.f;
                if (!project_to_tangent_plane(Vec3f(file_tangents[i]), m.normals[i], &t)) {
                    t = arbitrary_tangent(m.normals[i]);
                    w = 1.f;
                }
                m.tangents[i] = Vec4f(t, w);
            }
            m.had_tangents = true;
        } else {
            m.had_tangents = false;
            if (!m.uv0.empty())
                m.tangents = generate_tangents(m.positions, m.normals, m.uv0, m.indices);
        }

        return true;
    }

  private:
    [[noreturn]] void fail(const std::string &msg) const { throw Error(m_path + ": " + msg); }

    const std::string &m_path;
    const tinygltf::Model &m_model;
    const AccessorReader &m_reader;
};

}  // namespace

bool convert_primitive(const std::string &path, const tinygltf::Model &model,
                       const AccessorReader &reader, int mesh_index, int prim_index, Mesh *out,
                       PrimitiveFieldAttributes *field) {
    return PrimitiveConverter(path, model, reader).convert(mesh_index, prim_index, out, field);
}

}  // namespace microsculpt
