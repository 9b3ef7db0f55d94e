// core/gltf/src/gltf_accessors.cpp — checked reading and decoding of glTF accessors (strides,
// normalised integers, sparse substitution) and the writing of packed accessors
// (gltf_accessors.h).
#include "gltf_accessors.h"

#include <algorithm>
#include <cstring>
#include <limits>

#include "util/error.h"

namespace microsculpt {

int component_size(int component_type) {
    switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return -1;
    }
}

int component_count(int type) {
    switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    default: return -1;
    }
}

const char *type_name(int type) {
    switch (type) {
    case TINYGLTF_TYPE_SCALAR: return "SCALAR";
    case TINYGLTF_TYPE_VEC2: return "VEC2";
    case TINYGLTF_TYPE_VEC3: return "VEC3";
    case TINYGLTF_TYPE_VEC4: return "VEC4";
    default: return "non-vector";
    }
}

float component_to_float(const unsigned char *p, int component_type, bool normalized) {
    switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
        float f;
        std::memcpy(&f, p, 4);
        return f;
    }
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
        int8_t v;
        std::memcpy(&v, p, 1);
        return normalized ? std::max(float(v) / 127.f, -1.f) : float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
        uint8_t v = *p;
        return normalized ? float(v) / 255.f : float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
        int16_t v;
        std::memcpy(&v, p, 2);
        return normalized ? std::max(float(v) / 32767.f, -1.f) : float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        uint16_t v;
        std::memcpy(&v, p, 2);
        return normalized ? float(v) / 65535.f : float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
        uint32_t v;
        std::memcpy(&v, p, 4);
        return normalized ? float(double(v) / 4294967295.0) : float(v);
    }
    default: return 0.f;
    }
}

uint32_t component_to_index(const unsigned char *p, int component_type) {
    switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return *p;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        uint16_t v;
        std::memcpy(&v, p, 2);
        return v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
        uint32_t v;
        std::memcpy(&v, p, 4);
        return v;
    }
    default: return 0;
    }
}

// ---- reading ---------------------------------------------------------------------------------

void AccessorReader::fail(const std::string &msg) const { throw Error(m_prefix + msg); }

const tinygltf::Accessor &AccessorReader::accessor(int index, const std::string &what) const {
    if (index < 0 || size_t(index) >= m_model.accessors.size())
        fail(what + ": accessor " + std::to_string(index) + " out of range (" +
             std::to_string(m_model.accessors.size()) + " accessors)");
    return m_model.accessors[size_t(index)];
}

ElementSpan AccessorReader::element_span(int view, size_t offset, size_t count, size_t elem_size,
                                         bool allow_stride, const std::string &what) const {
    if (view < 0 || size_t(view) >= m_model.bufferViews.size())
        fail(what + ": bufferView " + std::to_string(view) + " out of range (" +
             std::to_string(m_model.bufferViews.size()) + " bufferViews)");
    const tinygltf::BufferView &bv = m_model.bufferViews[size_t(view)];
    if (bv.buffer < 0 || size_t(bv.buffer) >= m_model.buffers.size())
        fail(what + ": bufferView " + std::to_string(view) + ": buffer " +
             std::to_string(bv.buffer) + " out of range");
    const std::vector<unsigned char> &data = m_model.buffers[size_t(bv.buffer)].data;
    if (bv.byteOffset > data.size() || bv.byteLength > data.size() - bv.byteOffset)
        fail(what + ": bufferView " + std::to_string(view) + " (offset " +
             std::to_string(bv.byteOffset) + ", length " + std::to_string(bv.byteLength) +
             ") lies past the end of buffer " + std::to_string(bv.buffer) + " (" +
             std::to_string(data.size()) + " bytes)");
    size_t s = elem_size;
    if (allow_stride && bv.byteStride != 0) {
        if (bv.byteStride < elem_size)
            fail(what + ": bufferView " + std::to_string(view) + " byteStride " +
                 std::to_string(bv.byteStride) + " is smaller than the element size " +
                 std::to_string(elem_size));
        s = bv.byteStride;
    }
    if (count > 0) {
        // offset + (count − 1)·stride + elem_size ≤ byteLength, without overflow.
        bool ok = offset <= bv.byteLength && elem_size <= bv.byteLength - offset;
        if (ok) {
            size_t room = bv.byteLength - offset - elem_size;
            ok = (count - 1) <= room / s;
        }
        if (!ok)
            fail(what + ": " + std::to_string(count) + " elements of " + std::to_string(elem_size) +
                 " bytes (stride " + std::to_string(s) + ") at offset " + std::to_string(offset) +
                 " read past the end of bufferView " + std::to_string(view) + " (" +
                 std::to_string(bv.byteLength) + " bytes)");
    }
    return {data.data() + bv.byteOffset + offset, s};
}

std::vector<SparseEntry> AccessorReader::sparse_entries(const tinygltf::Accessor &acc,
                                                        size_t elem_size,
                                                        const std::string &what) const {
    std::vector<SparseEntry> out;
    const auto &sp = acc.sparse;
    if (!acc.sparse.isSparse || sp.count <= 0) return out;
    if (sp.indices.byteOffset < 0 || sp.values.byteOffset < 0)
        fail(what + ": sparse accessor with a negative byteOffset");
    int ict = sp.indices.componentType;
    if (ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
        ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
        fail(what + ": sparse indices have component type " + std::to_string(ict));
    size_t n = size_t(sp.count);
    ElementSpan ib = element_span(sp.indices.bufferView, size_t(sp.indices.byteOffset), n,
                                  size_t(component_size(ict)), false, what + " (sparse indices)");
    ElementSpan vb = element_span(sp.values.bufferView, size_t(sp.values.byteOffset), n, elem_size,
                                  false, what + " (sparse values)");
    out.reserve(n);
    for (size_t k = 0; k < n; ++k) {
        uint32_t i = component_to_index(ib.base + k * ib.stride, ict);
        if (i >= acc.count)
            fail(what + ": sparse index " + std::to_string(i) + " out of range (" +
                 std::to_string(acc.count) + " elements)");
        out.push_back({size_t(i), vb.base + k * vb.stride});
    }
    return out;
}

std::vector<float> AccessorReader::read_floats(int index, int type, const std::string &what) const {
    const tinygltf::Accessor &acc = accessor(index, what);
    if (acc.type != type)
        fail(what + ": accessor " + std::to_string(index) + " is " + type_name(acc.type) +
             ", expected " + type_name(type));
    int csize = component_size(acc.componentType);
    if (csize < 0)
        fail(what + ": accessor " + std::to_string(index) + " has unsupported component type " +
             std::to_string(acc.componentType));
    size_t nc = size_t(component_count(type));
    size_t elem = nc * size_t(csize);
    std::vector<float> out;
    auto decode = [&](const unsigned char *src, size_t i) {
        for (size_t c = 0; c < nc; ++c)
            out[i * nc + c] =
                component_to_float(src + c * size_t(csize), acc.componentType, acc.normalized);
    };
    if (acc.bufferView >= 0) {
        ElementSpan span =
            element_span(acc.bufferView, acc.byteOffset, acc.count, elem, true, what);
        out.resize(acc.count * nc);
        for (size_t i = 0; i < acc.count; ++i) decode(span.base + i * span.stride, i);
    } else {
        if (acc.count > kMaxUnbackedCount)
            fail(what + ": accessor " + std::to_string(index) +
                 " without bufferView has too many elements (" + std::to_string(acc.count) + ")");
        out.assign(acc.count * nc, 0.f);
    }
    for (const SparseEntry &s : sparse_entries(acc, elem, what)) decode(s.value, s.index);
    return out;
}

std::vector<uint32_t> AccessorReader::read_indices(int index, const std::string &what) const {
    const tinygltf::Accessor &acc = accessor(index, what);
    int ct = acc.componentType;
    if (acc.type != TINYGLTF_TYPE_SCALAR || (ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
                                             ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
                                             ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT))
        fail(what + ": accessor " + std::to_string(index) +
             " must be SCALAR unsigned byte/short/int");
    size_t csize = size_t(component_size(ct));
    std::vector<uint32_t> out;
    if (acc.bufferView >= 0) {
        ElementSpan span =
            element_span(acc.bufferView, acc.byteOffset, acc.count, csize, true, what);
        out.resize(acc.count);
        for (size_t i = 0; i < acc.count; ++i)
            out[i] = component_to_index(span.base + i * span.stride, ct);
    } else {
        if (acc.count > kMaxUnbackedCount)
            fail(what + ": accessor " + std::to_string(index) +
                 " without bufferView has too many elements (" + std::to_string(acc.count) + ")");
        out.assign(acc.count, 0u);
    }
    for (const SparseEntry &s : sparse_entries(acc, csize, what))
        out[s.index] = component_to_index(s.value, ct);
    return out;
}

std::vector<unsigned char> AccessorReader::dense_bytes(const tinygltf::Accessor &acc,
                                                       size_t elem_size,
                                                       const std::string &what) const {
    std::vector<unsigned char> dense(acc.count * elem_size, 0);
    if (acc.bufferView >= 0) {
        ElementSpan span =
            element_span(acc.bufferView, acc.byteOffset, acc.count, elem_size, true, what);
        for (size_t i = 0; i < acc.count; ++i)
            std::memcpy(&dense[i * elem_size], span.base + i * span.stride, elem_size);
    }
    for (const SparseEntry &s : sparse_entries(acc, elem_size, what))
        std::memcpy(&dense[s.index * elem_size], s.value, elem_size);
    return dense;
}

// ---- writing ---------------------------------------------------------------------------------

void AccessorWriter::align(size_t a) {
    while (m_bin.size() % a) m_bin.push_back(0);
}

int AccessorWriter::add_view(const void *data, size_t bytes, int target) {
    align(16);
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = m_bin.size();
    v.byteLength = bytes;
    v.target = target;
    const auto *p = static_cast<const unsigned char *>(data);
    m_bin.insert(m_bin.end(), p, p + bytes);
    m_model.bufferViews.push_back(v);
    return int(m_model.bufferViews.size()) - 1;
}

int AccessorWriter::add_float_accessor(const float *data, size_t count, int type, int nc,
                                       bool minmax) {
    tinygltf::Accessor a;
    a.bufferView = add_view(data, count * size_t(nc) * 4, TINYGLTF_TARGET_ARRAY_BUFFER);
    a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    a.count = count;
    a.type = type;
    if (minmax && count > 0) {
        a.minValues.assign(size_t(nc), std::numeric_limits<double>::infinity());
        a.maxValues.assign(size_t(nc), -std::numeric_limits<double>::infinity());
        for (size_t i = 0; i < count; ++i)
            for (int c = 0; c < nc; ++c) {
                double v = data[i * size_t(nc) + size_t(c)];
                a.minValues[size_t(c)] = std::min(a.minValues[size_t(c)], v);
                a.maxValues[size_t(c)] = std::max(a.maxValues[size_t(c)], v);
            }
    }
    m_model.accessors.push_back(a);
    return int(m_model.accessors.size()) - 1;
}

int AccessorWriter::add_index_accessor(const std::vector<uint32_t> &indices) {
    tinygltf::Accessor a;
    a.bufferView =
        add_view(indices.data(), indices.size() * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    a.count = indices.size();
    a.type = TINYGLTF_TYPE_SCALAR;
    m_model.accessors.push_back(a);
    return int(m_model.accessors.size()) - 1;
}

}  // namespace microsculpt
