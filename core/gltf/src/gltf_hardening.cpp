// core/gltf/src/gltf_hardening.cpp — the checks on a glTF input's raw bytes before tinygltf
// parses them, and the file and image hooks tinygltf reads through (gltf_hardening.h).
#include "gltf_hardening.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>

#include <nlohmann/json.hpp>

#include "util/budget.h"
#include "util/error.h"
#include "util/image_io.h"

namespace microsculpt {

std::string unreadable_file_reason(const std::string &path) {
    std::error_code ec;
    std::filesystem::file_status st = std::filesystem::status(path, ec);
    if (ec || !std::filesystem::exists(st)) return "no such file";
    if (std::filesystem::is_directory(st)) return "is a directory, not a file";
    if (!std::filesystem::is_regular_file(st)) return "is not a regular file";
    uintmax_t size = std::filesystem::file_size(path, ec);
    if (ec) return "cannot read its size";
    if (size > kMaxGltfFileBytes)
        return "file of " + std::to_string(size) + " bytes is larger than the 2 GiB limit";
    return "";
}

std::vector<unsigned char> read_file_bytes(const std::string &path) {
    std::string why = unreadable_file_reason(path);
    if (!why.empty()) throw Error(path + ": " + why);
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path + ": cannot open file");
    std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                     std::istreambuf_iterator<char>());
    if (in.bad()) throw Error(path + ": read error");
    return bytes;
}

std::string one_line(const std::string &s) {
    constexpr size_t kMaxLength = 400;
    std::string out;
    for (char c : s) {
        if (c == '\r') continue;
        // Bytes of a malformed file quoted by tinygltf: printable ASCII only, so the
        // message stays one valid UTF-8 line.
        if (c != '\n' &&
            (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f)) {
            out += '?';
            continue;
        }
        if (c == '\n') {
            if (!out.empty() && out.back() != ' ') out += "; ";
            continue;
        }
        out += c;
    }
    while (!out.empty() && (out.back() == ' ' || out.back() == ';')) out.pop_back();
    if (out.size() > kMaxLength) out = out.substr(0, kMaxLength) + "...";
    return out;
}

std::string format_number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

namespace {

uint32_t le32(const unsigned char *p) {
    return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

/// Fails when the JSON text nests deeper than kMaxJsonDepth (brackets inside strings do
/// not count).
void check_json_depth(const std::string &path, const unsigned char *p, size_t n) {
    int depth = 0;
    bool in_string = false, escaped = false;
    for (size_t i = 0; i < n; ++i) {
        unsigned char c = p[i];
        if (in_string) {
            if (escaped)
                escaped = false;
            else if (c == '\\')
                escaped = true;
            else if (c == '"')
                in_string = false;
        } else if (c == '"') {
            in_string = true;
        } else if (c == '{' || c == '[') {
            if (++depth > kMaxJsonDepth)
                throw Error(path + ": JSON nested deeper than " + std::to_string(kMaxJsonDepth) +
                            " levels (at byte " + std::to_string(i) + ")");
        } else if (c == '}' || c == ']') {
            --depth;
        }
    }
}

/// Images stored in bufferViews: the view must lie inside its buffer's declared length.
/// tinygltf hands such an image's bytes to the decoder without that check (a heap
/// overflow found by fuzz_export), so it is made on the JSON before tinygltf parses it.
void check_image_buffer_views(const std::string &path, const nlohmann::json &doc) {
    if (!doc.is_object() || !doc.contains("images") || !doc["images"].is_array()) return;
    auto count = [&](const char *key) {
        return doc.contains(key) && doc[key].is_array() ? doc[key].size() : size_t(0);
    };
    auto number = [](const nlohmann::json &o, const char *key, double fallback) {
        return o.is_object() && o.contains(key) && o[key].is_number() ? o[key].get<double>()
                                                                      : fallback;
    };
    const nlohmann::json &images = doc["images"];
    for (size_t i = 0; i < images.size(); ++i) {
        double v = number(images[i], "bufferView", -1);
        if (v < 0) continue;
        std::string what =
            path + ": image " + std::to_string(i) + ": bufferView " + format_number(v);
        if (!(v < double(count("bufferViews")) && v == std::floor(v)))
            throw Error(what + " out of range");
        const nlohmann::json &view = doc["bufferViews"][size_t(v)];
        double b = number(view, "buffer", -1);
        if (!(b >= 0 && b < double(count("buffers")) && b == std::floor(b)))
            throw Error(what + ": buffer " + format_number(b) + " out of range");
        double offset = number(view, "byteOffset", 0), length = number(view, "byteLength", -1);
        double size = number(doc["buffers"][size_t(b)], "byteLength", -1);
        if (!(offset >= 0 && length >= 0 && offset + length <= size))
            throw Error(what + " (offset " + format_number(offset) + ", length " +
                        format_number(length) + ") lies past the end of buffer " +
                        format_number(b) + " (" + format_number(size) + " bytes)");
    }
}

/// The checks on the document's JSON (once parsed): the schema's integer types and ranges,
/// and image bufferViews. A document that does not parse is left to tinygltf's message.
void check_json_document(const std::string &path, const unsigned char *text, size_t n) {
    const nlohmann::json doc = nlohmann::json::parse(text, text + n, nullptr, false);
    if (doc.is_discarded()) return;
    check_schema_types(path, doc);
    check_image_buffer_views(path, doc);
}

/// The GLB container (glTF §4.4): version 2, total length and chunk lengths inside the
/// file, a JSON chunk first; then the JSON's depth and its image bufferViews.
void check_glb_container(const std::string &path, const std::vector<unsigned char> &b) {
    if (b.size() < 20) throw Error(path + ": GLB file too short for its header");
    uint32_t version = le32(&b[4]), length = le32(&b[8]);
    if (version == 1)
        throw Error(path + ": GLB version 1 (glTF 1.0) is not supported; only glTF 2.0");
    if (version != 2) throw Error(path + ": unsupported GLB version " + std::to_string(version));
    if (length > b.size())
        throw Error(path + ": GLB header declares " + std::to_string(length) +
                    " bytes but the file has " + std::to_string(b.size()));
    if (length < 20)
        throw Error(path + ": GLB header length " + std::to_string(length) + " is too small");
    if (length < b.size())
        warning(path + ": GLB header declares " + std::to_string(length) +
                " bytes but the file has " + std::to_string(b.size()) +
                "; the bytes after the declared length are ignored");
    uint64_t json_length = le32(&b[12]);
    if (le32(&b[16]) != 0x4E4F534Au) throw Error(path + ": GLB first chunk is not JSON");
    if (20 + json_length > length)
        throw Error(path + ": GLB JSON chunk length " + std::to_string(json_length) +
                    " runs past the end of the file (" + std::to_string(length) + " bytes)");
    uint64_t at = 20 + json_length;
    while (at < length) {
        if (at + 8 > length)
            throw Error(path + ": GLB chunk header at byte " + std::to_string(at) +
                        " runs past the end of the file");
        uint64_t chunk_length = le32(&b[at]);
        if (at + 8 + chunk_length > length)
            throw Error(path + ": GLB chunk at byte " + std::to_string(at) + " (length " +
                        std::to_string(chunk_length) + ") runs past the end of the file (" +
                        std::to_string(length) + " bytes)");
        at += 8 + chunk_length;
    }
    check_json_depth(path, &b[20], size_t(json_length));
    check_json_document(path, &b[20], size_t(json_length));
}

// File access for tinygltf (external buffers and images): regular files only, at most
// kMaxGltfFileBytes, paths taken as written (no shell-style expansion).
bool fs_file_exists(const std::string &path, void *) {
    std::error_code ec;
    return std::filesystem::exists(path, ec);  // the reader says why a path is unusable
}
std::string fs_expand_path(const std::string &path, void *) { return path; }
bool fs_read_whole_file(std::vector<unsigned char> *out, std::string *err, const std::string &path,
                        void *opened) {
    try {
        *out = read_file_bytes(path);
        if (opened) static_cast<std::vector<std::string> *>(opened)->push_back(path);
        return true;
    } catch (const std::exception &e) {
        if (err) *err += std::string(e.what()) + "\n";
        return false;
    }
}
bool fs_write_whole_file(std::string *err, const std::string &path,
                         const std::vector<unsigned char> &, void *) {
    if (err) *err += path + ": the glTF loader does not write files\n";
    return false;
}

/// The file hooks of a document read from memory: it may refer to no file.
bool memory_file_exists(const std::string &, void *) { return true; }  // refused when read
bool memory_read_whole_file(std::vector<unsigned char> *, std::string *err, const std::string &,
                            void *) {
    if (err) *err += "not read: a document read from memory must embed its buffers and images\n";
    return false;
}

/// Width and height declared by a PNG or JPEG header; false for other formats or a
/// header too short to tell.
bool declared_image_size(const unsigned char *p, size_t n, uint64_t *w, uint64_t *h) {
    static const unsigned char png[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    auto be32 = [](const unsigned char *q) {
        return uint32_t(q[0]) << 24 | uint32_t(q[1]) << 16 | uint32_t(q[2]) << 8 | q[3];
    };
    if (n >= 24 && std::memcmp(p, png, 8) == 0 && std::memcmp(p + 12, "IHDR", 4) == 0) {
        *w = be32(p + 16);
        *h = be32(p + 20);
        return true;
    }
    if (n >= 4 && p[0] == 0xFF && p[1] == 0xD8) {
        // Walk the JPEG markers to the first start-of-frame (SOF0..SOF15 but DHT, JPG,
        // DAC), which holds height then width.
        size_t i = 2;
        while (i + 9 <= n) {
            if (p[i] != 0xFF) return false;
            unsigned char m = p[i + 1];
            if (m == 0xFF) {
                ++i;
                continue;
            }
            size_t len = size_t(p[i + 2]) << 8 | p[i + 3];
            if (m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC) {
                *h = size_t(p[i + 5]) << 8 | p[i + 6];
                *w = size_t(p[i + 7]) << 8 | p[i + 8];
                return true;
            }
            if (len < 2) return false;
            i += 2 + len;
        }
    }
    return false;
}

/// tinygltf's image decoder behind a check of the declared size against the memory
/// budget: the 8/16-bit decode plus the float RGBA texture made from it (24 bytes a
/// texel at most).
bool load_image_checked(tinygltf::Image *image, const int index, std::string *err,
                        std::string *warn, int req_width, int req_height,
                        const unsigned char *bytes, int size, void *user) {
    uint64_t w = 0, h = 0;
    if (size > 0 && declared_image_size(bytes, size_t(size), &w, &h)) {
        try {
            check_memory_budget(w * h, 24,
                                "image[" + std::to_string(index) + "] of " + std::to_string(w) +
                                    "x" + std::to_string(h) + " texels");
        } catch (const Error &e) {
            if (err) *err += std::string(e.what()) + "\n";
            return false;
        }
    }
    try {
        // stb_image decodes a cut JPEG as grey without a word: check the structure first.
        check_image_bytes(bytes, size_t(std::max(size, 0)), "image[" + std::to_string(index) + "]");
    } catch (const Error &e) {
        if (err) *err += std::string(e.what()) + "\n";
        return false;
    }
    return tinygltf::LoadImageData(image, index, err, warn, req_width, req_height, bytes, size,
                                   user);
}

}  // namespace

void check_gltf_bytes(const std::string &path, const std::vector<unsigned char> &bytes,
                      bool binary) {
    if (bytes.size() > std::numeric_limits<unsigned int>::max())
        throw Error(path + ": file too large for glTF (4 GiB or more)");
    if (binary) {
        check_glb_container(path, bytes);
    } else {
        check_json_depth(path, bytes.data(), bytes.size());
        check_json_document(path, bytes.data(), bytes.size());
    }
}

void check_asset_version(const std::string &path, const tinygltf::Asset &asset) {
    const std::string &v = asset.version;
    size_t dot = v.find('.');
    std::string major = v.substr(0, dot);
    if (major == "2") return;
    throw Error(path + ": glTF asset.version '" + v + "' is not supported; only glTF 2.0" +
                (major == "1" ? " (convert glTF 1.0 files with a glTF 1.0 → 2.0 converter)" : ""));
}

void install_tinygltf_hooks(tinygltf::TinyGLTF *ctx, bool external_files,
                            std::vector<std::string> *opened) {
    tinygltf::FsCallbacks fs{&fs_file_exists, &fs_expand_path, &fs_read_whole_file,
                             &fs_write_whole_file, opened};
    if (!external_files)
        fs = {&memory_file_exists, &fs_expand_path, &memory_read_whole_file, &fs_write_whole_file,
              nullptr};
    ctx->SetFsCallbacks(fs);
    // The default decoder reads its user data as tinygltf's private
    // LoadImageDataOption { bool preserve_channels; } (not in the public header).
    static const struct { bool preserve_channels; } keep_channels{true};
    ctx->SetImageLoader(&load_image_checked,
                        const_cast<void *>(static_cast<const void *>(&keep_channels)));
}

std::string image_uri_note(const std::string &err, const std::vector<unsigned char> &bytes,
                           bool binary) {
    size_t at = err.find("image[");
    if (at == std::string::npos) return "";
    int index = std::atoi(err.c_str() + at + 6);
    try {
        const char *text = reinterpret_cast<const char *>(bytes.data());
        size_t n = bytes.size();
        if (binary) {
            text += 20;
            n = le32(&bytes[12]);
        }
        nlohmann::json doc = nlohmann::json::parse(text, text + n);
        const nlohmann::json &uri = doc.at("images").at(size_t(index)).at("uri");
        std::string u = uri.get<std::string>();
        if (u.compare(0, 5, "data:") == 0) return "";
        return " (image URI '" + one_line(u) + "')";
    } catch (const std::exception &) {
        return "";
    }
}

}  // namespace microsculpt
