// core/gltf/src/gltf_source_copy.cpp — the loaded document copied into an export: buffers merged
// into one, sparse accessors written dense (tinygltf does not write them), and the source's
// own images carried over — as the bufferView they were, as their external file (copied
// beside a .gltf, embedded in a .glb) or, for a data URI, re-encoded losslessly as a PNG
// (gltf_export_document.h).
#include <cctype>
#include <cstring>
#include <filesystem>
#include <string>

#include "gltf_accessors.h"
#include "gltf_export_document.h"
#include "gltf_hardening.h"
#include "gltf_source.h"
#include "util/budget.h"
#include "util/error.h"
#include "util/image_io.h"

namespace microsculpt {

namespace {

namespace fs = std::filesystem;

/// %XX decoding of a relative URI.
std::string url_decode(const std::string &s) {
    std::string out;
    for (size_t i = 0; i < s.size(); ++i) {
        if (s[i] == '%' && i + 2 < s.size() &&
            std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
            std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
            out += char(std::stoi(s.substr(i + 1, 2), nullptr, 16));
            i += 2;
        } else {
            out += s[i];
        }
    }
    return out;
}

/// The decoded pixels of a glTF image as an Image normalised to [0,1].
Image pixels_of(const tinygltf::Image &gi) {
    Image img(gi.width, gi.height, gi.component);
    size_t n = size_t(gi.width) * size_t(gi.height) * size_t(gi.component);
    for (size_t i = 0; i < n; ++i) {
        if (gi.bits == 16) {
            uint16_t v;
            std::memcpy(&v, &gi.image[2 * i], 2);
            img.data()[i] = Float(v) / 65535.f;
        } else {
            img.data()[i] = Float(gi.image[i]) / 255.f;
        }
    }
    return img;
}

/// The dense bytes of every sparse accessor of `model` (index, bytes), in accessor order,
/// read through the shared accessor reader: every index and byte range is checked, and
/// each accessor's size against the memory budget, before anything is allocated.
std::vector<std::pair<size_t, std::vector<unsigned char>>> dense_sparse_accessors(
    const tinygltf::Model &model, const std::string &path) {
    std::vector<std::pair<size_t, std::vector<unsigned char>>> out;
    const AccessorReader reader(model, "");
    for (size_t k = 0; k < model.accessors.size(); ++k) {
        const tinygltf::Accessor &a = model.accessors[k];
        if (!a.sparse.isSparse) continue;
        int cs = tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType));
        int nc = tinygltf::GetNumComponentsInType(uint32_t(a.type));
        if (cs <= 0 || nc <= 0) throw Error(path + ": sparse accessor of unknown type");
        size_t elem = size_t(cs) * size_t(nc);
        const std::string what = path + ": sparse accessor '" + a.name + "'";
        check_memory_budget(a.count, elem, what);
        if (a.sparse.count < 0 || size_t(a.sparse.count) > a.count)
            throw Error(what + ": sparse count out of range");
        out.emplace_back(k, reader.dense_bytes(a, elem, what));
    }
    return out;
}

}  // namespace

void copy_source_document(const GltfSource &src, const std::string &path, ExportDocument *doc) {
    doc->model = src.model;
    tinygltf::Model &model = doc->model;
    // Read before the buffers move: the reader checks against each view's own buffer.
    auto dense = dense_sparse_accessors(model, path);

    // All input buffers become one (each at a 16-byte aligned offset, so accessor alignment
    // is kept); new data is appended after them.
    AccessorWriter writer = doc->accessors();
    std::vector<size_t> offset(model.buffers.size());
    for (size_t b = 0; b < model.buffers.size(); ++b) {
        writer.align(16);
        offset[b] = doc->bin.size();
        const auto &d = model.buffers[b].data;
        doc->bin.insert(doc->bin.end(), d.begin(), d.end());
    }
    for (tinygltf::BufferView &v : model.bufferViews) {
        if (v.buffer < 0 || size_t(v.buffer) >= offset.size())
            throw Error(path + ": bufferView refers to a missing buffer");
        v.byteOffset += offset[size_t(v.buffer)];
        v.buffer = 0;
    }
    model.buffers.clear();

    for (auto &[index, bytes] : dense) {
        tinygltf::Accessor &a = model.accessors[index];
        a.bufferView = writer.add_view(bytes.data(), bytes.size(), -1);
        a.byteOffset = 0;
        a.sparse = tinygltf::Accessor().sparse;
    }
}

nlohmann::json carry_source_image(const tinygltf::Image &gi, size_t index, const GltfSource *src,
                                  ImageStore *store) {
    nlohmann::json j;
    const ExportTarget &target = store->target();
    if (gi.bufferView >= 0) {
        j["bufferView"] = gi.bufferView;
        j["mimeType"] = gi.mimeType.empty() ? std::string("image/png") : gi.mimeType;
    } else if (!gi.uri.empty()) {
        fs::path file = fs::path(src ? src->base_dir : ".") / url_decode(gi.uri);
        std::string mime = gi.mimeType;
        if (mime.empty()) mime = file_extension(gi.uri) == ".png" ? "image/png" : "image/jpeg";
        if (store->binary()) {
            j = store->embed(read_file_bytes(file.string()), mime, "");
        } else {
            std::error_code ec;
            fs::path dst = fs::path(target.dir.empty() ? "." : target.dir) / url_decode(gi.uri);
            if (fs::exists(dst, ec) && fs::equivalent(file, dst, ec)) {
                j["uri"] = gi.uri;  // already beside the output
            } else {
                j["uri"] =
                    store->copy_file(file.filename().string(), read_file_bytes(file.string()));
            }
        }
    } else {
        // A data URI: the pixels were decoded at load; re-encoded losslessly.
        j = store->png(pixels_of(gi), false, gi.bits == 16 ? 16 : 8,
                       target.stem + "_image" + std::to_string(index) + ".png");
    }
    if (!gi.name.empty()) j["name"] = gi.name;
    return j;
}

}  // namespace microsculpt
