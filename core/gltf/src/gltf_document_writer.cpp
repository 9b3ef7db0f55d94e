// core/gltf/src/gltf_document_writer.cpp — writing an export's document: where its images go
// (bufferViews of a GLB, or PNG and copied files beside a .gltf, under unique names), and
// the serialisation — tinygltf writes the JSON, nlohmann fixes what tinygltf gets wrong and
// adds the buffer and image entries, then the .gltf text (with its .bin) or the GLB
// container (glTF §4.4: header, JSON chunk padded with spaces, BIN chunk)
// (gltf_export_document.h).
#include <algorithm>
#include <filesystem>
#include <sstream>

#include "gltf_export_document.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/image_io.h"

namespace microsculpt {

namespace fs = std::filesystem;
using json = nlohmann::json;

int ExportDocument::add_new_image(NewImage image, const std::string &image_name) {
    new_images.push_back(std::move(image));
    tinygltf::Image gi;
    gi.name = image_name;
    gi.mimeType = "image/png";
    model.images.push_back(gi);
    new_image_index.push_back(int(model.images.size()) - 1);
    return new_image_index.back();
}

void ExportDocument::add_used(const std::string &e) {
    if (std::find(model.extensionsUsed.begin(), model.extensionsUsed.end(), e) ==
        model.extensionsUsed.end())
        model.extensionsUsed.push_back(e);
}

int gltf_wrap_mode(WrapMode w) {
    return w == WrapMode::ClampToEdge      ? TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE
           : w == WrapMode::MirroredRepeat ? TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT
                                           : TINYGLTF_TEXTURE_WRAP_REPEAT;
}

tinygltf::Value texture_transform_value(const TextureRef &ref) {
    tinygltf::Value::Object t;
    t["offset"] = tinygltf::Value(tinygltf::Value::Array{tinygltf::Value(double(ref.offset.x)),
                                                         tinygltf::Value(double(ref.offset.y))});
    t["scale"] = tinygltf::Value(tinygltf::Value::Array{tinygltf::Value(double(ref.scale.x)),
                                                        tinygltf::Value(double(ref.scale.y))});
    t["rotation"] = tinygltf::Value(double(ref.rotation));
    return tinygltf::Value(t);
}

// ---- images ------------------------------------------------------------------------------

ImageStore::ImageStore(ExportDocument *doc, const ExportTarget &target)
    : m_doc(*doc), m_target(target) {
    m_used_names.insert(target.stem + (target.binary ? ".glb" : ".gltf"));
    m_used_names.insert(target.stem + ".bin");
}

std::string ImageStore::unique_name(std::string name) {
    std::string stem = fs::path(name).stem().string(), ext = fs::path(name).extension().string();
    for (int k = 1; m_used_names.count(name); ++k) name = stem + "_" + std::to_string(k) + ext;
    m_used_names.insert(name);
    return name;
}

json ImageStore::embed(const std::vector<unsigned char> &bytes, const std::string &mime,
                       const std::string &name) {
    json j;
    j["bufferView"] = m_doc.accessors().add_view(bytes.data(), bytes.size(), -1);
    j["mimeType"] = mime;
    if (!name.empty()) j["name"] = name;
    return j;
}

json ImageStore::png(const Image &img, bool srgb, int bits, const std::string &file_name) {
    LdrOptions lo;
    lo.srgb = srgb;
    lo.bits = bits;
    if (m_target.binary) return embed(encode_ldr(img, ".png", lo, m_target.path), "image/png", "");
    std::string name = unique_name(file_name);
    write_ldr(m_target.files->add((fs::path(m_target.dir) / name).string()), img, lo);
    json j;
    j["uri"] = name;
    return j;
}

std::string ImageStore::copy_file(const std::string &file_name,
                                  const std::vector<unsigned char> &bytes) {
    std::string name = unique_name(file_name);
    m_target.files->add_bytes((fs::path(m_target.dir) / name).string(), bytes.data(), bytes.size());
    return name;
}

// ---- the document --------------------------------------------------------------------------

namespace {

/// The image entries: new images encoded, the source's carried.
json write_images(ExportDocument *doc, const GltfSource *src, ImageStore *store) {
    json images = json::array();
    size_t next_new = 0;
    for (size_t i = 0; i < doc->model.images.size(); ++i) {
        const tinygltf::Image &gi = doc->model.images[i];
        if (next_new < doc->new_image_index.size() && int(i) == doc->new_image_index[next_new]) {
            const NewImage &ni = doc->new_images[next_new++];
            json j = store->png(*ni.image, ni.srgb, ni.bits, ni.name);
            if (!store->binary() || !gi.name.empty()) j["name"] = gi.name;
            images.push_back(std::move(j));
            continue;
        }
        images.push_back(carry_source_image(gi, i, src, store));
    }
    doc->model.images.clear();
    return images;
}

}  // namespace

std::string serialise_document(ExportDocument *doc, const GltfSource *src,
                               const ExportTarget &target) {
    ImageStore store(doc, target);
    json images = write_images(doc, src, &store);
    std::ostringstream ss;
    tinygltf::TinyGLTF ctx;
    if (!ctx.WriteGltfSceneToStream(&doc->model, ss, false, false))
        throw Error(target.path + ": could not serialise the glTF document");
    json j = json::parse(ss.str());
    // tinygltf writes an object with no members (a scene without nodes, an empty
    // node) as null, which glTF and its own loader refuse: write {} (found by
    // fuzz_export).
    for (auto &kv : j.items())
        if (kv.value().is_array())
            for (json &e : kv.value())
                if (e.is_null()) e = json::object();
    // tinygltf writes "zfar": 0 for a camera without zfar (an infinite perspective);
    // glTF requires zfar > znear when present, so an absent zfar stays absent.
    if (j.contains("cameras"))
        for (json &c : j["cameras"])
            if (c.contains("perspective") && c["perspective"].contains("zfar") &&
                !(c["perspective"]["zfar"].get<double>() > 0))
                c["perspective"].erase("zfar");
    std::vector<unsigned char> &bin = doc->bin;
    doc->accessors().align(4);
    if (!images.empty()) j["images"] = std::move(images);
    if (!bin.empty()) {
        json buffer = {{"byteLength", bin.size()}};
        if (!target.binary) {
            std::string bin_name = target.stem + ".bin";
            buffer["uri"] = bin_name;
            target.files->add_bytes((fs::path(target.dir) / bin_name).string(), bin.data(),
                                    bin.size());
        }
        j["buffers"] = json::array({buffer});
    }
    std::string text = j.dump(target.binary ? -1 : 1);
    if (!target.binary) return text;

    while (text.size() % 4) text += ' ';
    std::string glb;
    glb.reserve(28 + text.size() + bin.size());
    auto put32 = [&](uint32_t v) {
        for (int k = 0; k < 4; ++k) glb.push_back(char(uint8_t(v >> (8 * k))));
    };
    const uint32_t total =
        12 + 8 + uint32_t(text.size()) + (bin.empty() ? 0 : 8 + uint32_t(bin.size()));
    put32(0x46546C67u);  // "glTF"
    put32(2);
    put32(total);
    put32(uint32_t(text.size()));
    put32(0x4E4F534Au);  // "JSON"
    glb += text;
    if (!bin.empty()) {
        put32(uint32_t(bin.size()));
        put32(0x004E4942u);  // "BIN\0"
        glb.append(reinterpret_cast<const char *>(bin.data()), bin.size());
    }
    return glb;
}

}  // namespace microsculpt
