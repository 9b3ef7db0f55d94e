// core/gltf/src/gltf_schema_types.cpp — the JSON types and ranges of the glTF 2.0 schema's
// integer properties (indices, offsets, counts, enums), checked on the document before
// tinygltf parses it (gltf_hardening.h check_schema_types).
//
// Why: tinygltf reads an optional integer it cannot parse — a string, a fraction, 1e308,
// 2^31 — as absent, so `"bufferView": 2147483648` became an accessor of zeros and
// `"byteOffset": "x"` an offset of 0, silently (found by scripts/sweep_adversarial.py). The
// glTF Validator reports these as TYPE_MISMATCH / VALUE_NOT_IN_RANGE errors; here they are
// one Error naming the file and the JSON path ("meshes[0].primitives[1].mode").
// Conventions: a glTF id is an integer in 0..2^31-1 (tinygltf stores int); whether it
// points inside its array is the importer's check. Unknown members and extensions other
// than those listed are left to tinygltf and the importer.
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "gltf_hardening.h"
#include "util/error.h"

namespace microsculpt {

namespace {

using json = nlohmann::json;

constexpr int64_t kMaxId = 2147483647;  // tinygltf's int

class SchemaTypes {
  public:
    explicit SchemaTypes(const std::string &path) : m_path(path) {}

    void document(const json &doc) {
        if (!doc.is_object()) return;  // tinygltf reports it
        integer(doc, "scene", "scene", 0, kMaxId);
        each(doc, "scenes",
             [&](const json &s, const std::string &at) { ids(s, "nodes", at + ".nodes"); });
        each(doc, "nodes", [&](const json &n, const std::string &at) { node(n, at); });
        each(doc, "meshes", [&](const json &m, const std::string &at) {
            each(m, "primitives",
                 [&](const json &p, const std::string &pat) { primitive(p, at + "." + pat); });
        });
        each(doc, "accessors", [&](const json &a, const std::string &at) { accessor(a, at); });
        each(doc, "bufferViews", [&](const json &v, const std::string &at) {
            integer(v, "buffer", at + ".buffer", 0, kMaxId);
            integer(v, "byteOffset", at + ".byteOffset", 0, INT64_MAX);
            integer(v, "byteLength", at + ".byteLength", 1, INT64_MAX);
            integer(v, "byteStride", at + ".byteStride", 4, 252);
            integer(v, "target", at + ".target", 0, kMaxId);
        });
        each(doc, "buffers", [&](const json &b, const std::string &at) {
            integer(b, "byteLength", at + ".byteLength", 1, INT64_MAX);
        });
        each(doc, "textures", [&](const json &t, const std::string &at) {
            integer(t, "sampler", at + ".sampler", 0, kMaxId);
            integer(t, "source", at + ".source", 0, kMaxId);
        });
        each(doc, "images", [&](const json &i, const std::string &at) {
            integer(i, "bufferView", at + ".bufferView", 0, kMaxId);
        });
        each(doc, "samplers", [&](const json &s, const std::string &at) {
            for (const char *k : {"magFilter", "minFilter", "wrapS", "wrapT"})
                integer(s, k, at + "." + k, 0, kMaxId);
        });
        each(doc, "materials",
             [&](const json &m, const std::string &at) { texture_infos(m, at, 0); });
        each(doc, "skins", [&](const json &s, const std::string &at) {
            integer(s, "inverseBindMatrices", at + ".inverseBindMatrices", 0, kMaxId);
            integer(s, "skeleton", at + ".skeleton", 0, kMaxId);
            ids(s, "joints", at + ".joints");
        });
        each(doc, "animations", [&](const json &a, const std::string &at) {
            each(a, "samplers", [&](const json &s, const std::string &sat) {
                integer(s, "input", at + "." + sat + ".input", 0, kMaxId);
                integer(s, "output", at + "." + sat + ".output", 0, kMaxId);
            });
            each(a, "channels", [&](const json &c, const std::string &cat) {
                integer(c, "sampler", at + "." + cat + ".sampler", 0, kMaxId);
                if (c.contains("target") && c["target"].is_object())
                    integer(c["target"], "node", at + "." + cat + ".target.node", 0, kMaxId);
            });
        });
    }

  private:
    void node(const json &n, const std::string &at) {
        for (const char *k : {"camera", "skin", "mesh"}) integer(n, k, at + "." + k, 0, kMaxId);
        ids(n, "children", at + ".children");
        if (const json *light = nested(n, {"extensions", "KHR_lights_punctual"}))
            integer(*light, "light", at + ".extensions.KHR_lights_punctual.light", 0, kMaxId);
    }

    void primitive(const json &p, const std::string &at) {
        integer(p, "indices", at + ".indices", 0, kMaxId);
        integer(p, "material", at + ".material", 0, kMaxId);
        integer(p, "mode", at + ".mode", 0, 6);
        if (p.contains("attributes") && p["attributes"].is_object())
            for (const auto &[name, v] : p["attributes"].items())
                id_value(v, at + ".attributes." + name);
        each(p, "targets", [&](const json &t, const std::string &tat) {
            if (t.is_object())
                for (const auto &[name, v] : t.items()) id_value(v, at + "." + tat + "." + name);
        });
    }

    void accessor(const json &a, const std::string &at) {
        integer(a, "bufferView", at + ".bufferView", 0, kMaxId);
        integer(a, "byteOffset", at + ".byteOffset", 0, INT64_MAX);
        integer(a, "componentType", at + ".componentType", 0, kMaxId);
        integer(a, "count", at + ".count", 1, INT64_MAX);
        if (!a.contains("sparse") || !a["sparse"].is_object()) return;
        const json &s = a["sparse"];
        integer(s, "count", at + ".sparse.count", 1, INT64_MAX);
        for (const char *part : {"indices", "values"}) {
            if (!s.contains(part) || !s[part].is_object()) continue;
            const std::string pat = at + ".sparse." + part;
            integer(s[part], "bufferView", pat + ".bufferView", 0, kMaxId);
            integer(s[part], "byteOffset", pat + ".byteOffset", 0, INT64_MAX);
            integer(s[part], "componentType", pat + ".componentType", 0, kMaxId);
        }
    }

    /// Every member named "...Texture" below a material (the core textures, and those of
    /// extensions such as KHR_materials_anisotropy) is a textureInfo: index and texCoord.
    void texture_infos(const json &o, const std::string &at, int depth) {
        if (!o.is_object() || depth > 4) return;
        for (const auto &[key, v] : o.items()) {
            if (!v.is_object() || key == "extras") continue;
            const std::string kat = at + "." + key;
            if (key.size() > 7 && key.compare(key.size() - 7, 7, "Texture") == 0) {
                integer(v, "index", kat + ".index", 0, kMaxId);
                integer(v, "texCoord", kat + ".texCoord", 0, kMaxId);
                if (const json *tt = nested(v, {"extensions", "KHR_texture_transform"}))
                    integer(*tt, "texCoord", kat + ".extensions.KHR_texture_transform.texCoord", 0,
                            kMaxId);
            } else {
                texture_infos(v, kat, depth + 1);
            }
        }
    }

    template <typename F>
    void each(const json &o, const char *key, F &&f) {
        if (!o.is_object() || !o.contains(key) || !o[key].is_array()) return;
        const json &list = o[key];
        for (size_t i = 0; i < list.size(); ++i)
            f(list[i], std::string(key) + "[" + std::to_string(i) + "]");
    }

    void ids(const json &o, const char *key, const std::string &at) {
        if (!o.is_object() || !o.contains(key) || !o[key].is_array()) return;
        const json &list = o[key];
        for (size_t i = 0; i < list.size(); ++i)
            id_value(list[i], at + "[" + std::to_string(i) + "]");
    }

    static const json *nested(const json &o, std::initializer_list<const char *> keys) {
        const json *at = &o;
        for (const char *k : keys) {
            if (!at->is_object() || !at->contains(k)) return nullptr;
            at = &(*at)[k];
        }
        return at->is_object() ? at : nullptr;
    }

    void integer(const json &o, const char *key, const std::string &at, int64_t lo, int64_t hi) {
        if (o.is_object() && o.contains(key)) value(o[key], at, lo, hi);
    }

    void id_value(const json &v, const std::string &at) { value(v, at, 0, kMaxId); }

    void value(const json &v, const std::string &at, int64_t lo, int64_t hi) {
        const std::string range = std::to_string(lo) + ".." + std::to_string(hi);
        if (v.is_number_unsigned()) {
            if (v.get<uint64_t>() <= uint64_t(hi) && int64_t(v.get<uint64_t>()) >= lo) return;
        } else if (v.is_number_integer()) {
            if (v.get<int64_t>() >= lo && v.get<int64_t>() <= hi) return;
        } else {
            throw Error(m_path + ": " + at + " must be an integer in " + range + " (got " +
                        one_line(v.dump()) + ")");
        }
        throw Error(m_path + ": " + at + " is " + v.dump() + ", outside " + range);
    }

    const std::string &m_path;
};

}  // namespace

void check_schema_types(const std::string &path, const nlohmann::json &doc) {
    SchemaTypes(path).document(doc);
}

}  // namespace microsculpt
