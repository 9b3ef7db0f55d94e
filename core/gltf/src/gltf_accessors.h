// core/gltf/src/gltf_accessors.h — PRIVATE to core's glTF code: the one reader and writer of
// glTF accessors (glTF §3.6), shared by the loader and the exporter.
//
// Reading (AccessorReader) checks everything untrusted before a byte is read: accessor,
// bufferView and buffer indices, every element of `count` elements of `elem` bytes
// `stride` apart inside its bufferView and the view inside its buffer (without integer
// overflow), strides no smaller than an element, sparse indices (unsigned byte, short or
// int) inside the accessor, and at most kMaxUnbackedCount elements for an accessor
// without a bufferView. Decoding follows glTF §3.11: floats as stored, normalised integers
// to [0, 1] or [−1, 1] (signed values max(c / (2^(b−1) − 1), −1)), unnormalised integers
// as their value (KHR_mesh_quantization), sparse substitutions applied last.
// Errors throw microsculpt::Error(prefix + what + ": ..."), `what` naming the attribute
// ("mesh 'Body' primitive 0: attribute NORMAL").
// Writing (AccessorWriter) appends tightly packed data to one binary buffer (buffer 0),
// each bufferView at a 16-byte aligned offset.
#pragma once

#include <tiny_gltf.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace microsculpt {

/// Largest element count accepted for an accessor without a bufferView (all zeros or
/// sparse): keeps a hostile count from allocating without bound.
constexpr size_t kMaxUnbackedCount = size_t(1) << 26;

/// Bytes of one component (1, 2 or 4), −1 for a type microsculpt does not decode (INT,
/// DOUBLE, unknown).
int component_size(int component_type);
/// Components of an element: 1 (SCALAR) to 4 (VEC4), −1 for matrices and unknown types.
int component_count(int type);
/// "SCALAR", "VEC2", ... for messages.
const char *type_name(int type);

/// One component as float: floats as they are, integers normalised or not (above).
float component_to_float(const unsigned char *p, int component_type, bool normalized);
/// One unsigned index component (u8/u16/u32); 0 for another type.
uint32_t component_to_index(const unsigned char *p, int component_type);

/// `count` checked elements: element i starts at base + i·stride.
struct ElementSpan {
    const unsigned char *base = nullptr;
    size_t stride = 0;
};

/// A sparse substitution: element `index` takes the value at `value`.
struct SparseEntry {
    size_t index;
    const unsigned char *value;
};

/// Reads the accessors of one parsed document (its buffers as tinygltf loaded them).
class AccessorReader {
  public:
    /// `prefix` starts every message (the file: "scene.gltf: ").
    AccessorReader(const tinygltf::Model &model, std::string prefix)
        : m_model(model), m_prefix(std::move(prefix)) {}

    const tinygltf::Accessor &accessor(int index, const std::string &what) const;
    /// Checks `count` elements of `elem_size` bytes from `offset` in bufferView `view`
    /// (the view's byteStride when `allow_stride` and it has one, else tightly packed).
    ElementSpan element_span(int view, size_t offset, size_t count, size_t elem_size,
                             bool allow_stride, const std::string &what) const;
    /// The sparse substitutions of `acc` (elements of `elem_size` bytes), in file order;
    /// none when it is not sparse.
    std::vector<SparseEntry> sparse_entries(const tinygltf::Accessor &acc, size_t elem_size,
                                            const std::string &what) const;

    /// Accessor `index` of glTF `type` decoded as floats (count × components).
    std::vector<float> read_floats(int index, int type, const std::string &what) const;
    /// A SCALAR u8/u16/u32 index accessor.
    std::vector<uint32_t> read_indices(int index, const std::string &what) const;
    /// The elements of `acc` (`elem_size` bytes each, any component type) as tightly
    /// packed bytes: strided data gathered, zeros without a bufferView, sparse values
    /// substituted. The caller bounds acc.count (the memory budget) first.
    std::vector<unsigned char> dense_bytes(const tinygltf::Accessor &acc, size_t elem_size,
                                           const std::string &what) const;

  private:
    [[noreturn]] void fail(const std::string &msg) const;
    const tinygltf::Model &m_model;
    std::string m_prefix;
};

/// Appends accessors to a document whose binary data is one buffer (buffer 0, `bin`).
class AccessorWriter {
  public:
    AccessorWriter(tinygltf::Model *model, std::vector<unsigned char> *bin)
        : m_model(*model), m_bin(*bin) {}

    /// Pads the buffer to a multiple of `a` bytes.
    void align(size_t a);
    /// A bufferView of `bytes` bytes copied at the next 16-byte boundary; `target` is
    /// TINYGLTF_TARGET_* or −1. Returns its index.
    int add_view(const void *data, size_t bytes, int target);
    /// A tightly packed float accessor of `count` elements of `nc` components (glTF
    /// `type`), with min/max when asked (POSITION requires them). Returns its index.
    int add_float_accessor(const float *data, size_t count, int type, int nc, bool minmax = false);
    /// A SCALAR unsigned-int index accessor. Returns its index.
    int add_index_accessor(const std::vector<uint32_t> &indices);

  private:
    tinygltf::Model &m_model;
    std::vector<unsigned char> &m_bin;
};

}  // namespace microsculpt
