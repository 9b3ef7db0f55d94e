// core/util/src/image_readers.cpp — open_png (stb_image) and open_exr (OpenEXR) for
// read_image (image_readers.h). Integer codes become float as OpenImageIO's conversion
// does it: code × (1 / 255) or code × (1 / 65535) in float (not a division, which rounds
// differently for some codes). Channel counts follow libpng's expansion as OpenImageIO
// requests it: palette → RGB, tRNS → an alpha channel, 1/2/4-bit grey → 8-bit.
#include "image_readers.h"

#include <stb_image.h>

#include <Imath/ImathBox.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputPart.h>
#include <OpenEXR/ImfMultiPartInputFile.h>

#include <algorithm>
#include <cctype>
#include <climits>
#include <cstdint>
#include <cstring>

#include "util/error.h"

namespace microsculpt {

namespace {

uint32_t be32(const unsigned char *p) {
    return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | uint32_t(p[3]);
}

class PngReader final : public oiio::Reader {
  public:
    PngReader(const std::string &path, std::vector<unsigned char> bytes)
        : m_path(path), m_bytes(std::move(bytes)) {
        // check_image_bytes has walked the chunks: IHDR first, each chunk complete.
        const unsigned char *b = m_bytes.data();
        const int depth = b[24], colour_type = b[25];
        bool trns = false;
        for (size_t at = 8; at + 8 <= m_bytes.size();) {
            const uint32_t n = be32(b + at);
            if (std::memcmp(b + at + 4, "tRNS", 4) == 0) trns = true;
            if (std::memcmp(b + at + 4, "IDAT", 4) == 0) break;  // tRNS precedes IDAT
            at += 12 + size_t(n);
        }
        int channels = 0;
        switch (colour_type) {
        case 0: channels = 1 + int(trns); break;
        case 2: channels = 3 + int(trns); break;
        case 3: channels = 3 + int(trns); break;
        case 4: channels = 2; break;
        default: channels = 4; break;
        }
        m_sixteen = depth == 16;
        m_spec.width = int(be32(b + 16));
        m_spec.height = int(be32(b + 20));
        m_spec.nchannels = channels;
        m_spec.alpha_channel = channels == 2 || channels == 4 ? channels - 1 : -1;
        static const char *const kNames[4][4] = {
            {"Y"}, {"Y", "A"}, {"R", "G", "B"}, {"R", "G", "B", "A"}};
        for (int c = 0; c < channels; ++c) m_spec.channel_names.push_back(kNames[channels - 1][c]);
    }
    const oiio::FileSpec &spec() const override { return m_spec; }
    bool read_float(float *out, std::string *error) override {
        if (m_bytes.size() > size_t(INT_MAX)) {
            *error = "PNG file larger than 2 GiB";
            return false;
        }
        int w = 0, h = 0, n = 0;
        const int want = m_spec.nchannels;
        const size_t count = size_t(m_spec.width) * size_t(m_spec.height) * size_t(want);
        void *px = m_sixteen ? static_cast<void *>(stbi_load_16_from_memory(
                                   m_bytes.data(), int(m_bytes.size()), &w, &h, &n, want))
                             : static_cast<void *>(stbi_load_from_memory(
                                   m_bytes.data(), int(m_bytes.size()), &w, &h, &n, want));
        if (!px || w != m_spec.width || h != m_spec.height) {
            *error = px ? "PNG size changed while decoding" : stbi_failure_reason();
            stbi_image_free(px);
            return false;
        }
        if (m_sixteen) {
            const float scale = 1.0f / 65535.0f;
            const auto *v = static_cast<const uint16_t *>(px);
            for (size_t i = 0; i < count; ++i) out[i] = float(v[i]) * scale;
        } else {
            const float scale = 1.0f / 255.0f;
            const auto *v = static_cast<const uint8_t *>(px);
            for (size_t i = 0; i < count; ++i) out[i] = float(v[i]) * scale;
        }
        stbi_image_free(px);
        return true;
    }

  private:
    std::string m_path;
    std::vector<unsigned char> m_bytes;
    bool m_sixteen = false;
    oiio::FileSpec m_spec;
};

bool iequals(const std::string &a, const char *b) {
    if (a.size() != std::strlen(b)) return false;
    for (size_t i = 0; i < a.size(); ++i)
        if (std::tolower((unsigned char)a[i]) != std::tolower((unsigned char)b[i])) return false;
    return true;
}

struct ChannelKey {
    std::string name, layer, suffix;
    int special = 10000;
};

ChannelKey channel_key(const std::string &name) {
    ChannelKey k;
    k.name = name;
    const size_t dot = name.rfind('.');
    k.layer = dot == std::string::npos ? "" : name.substr(0, dot + 1);
    k.suffix = dot == std::string::npos ? name : name.substr(dot + 1);
    return k;
}

/// OpenImageIO's rank of a channel suffix within its layer; a layer holding X and Y or Z
/// (a position or a normal) ranks X, Y, Z first instead.
int special_rank(const std::string &suffix, bool xyz_layer) {
    static const char *const kUsual[] = {"R",    "Red",  "G",  "Green", "B",     "Blue", "Y",
                                         "real", "imag", "A",  "Alpha", "AR",    "RA",   "AG",
                                         "GA",   "AB",   "BA", "Z",     "Depth", "Zback"};
    static const char *const kXyz[] = {"R",  "Red", "G",    "Green", "B",  "Blue",  "X",
                                       "Y",  "Z",   "real", "imag",  "A",  "Alpha", "AR",
                                       "RA", "AG",  "GA",   "AB",    "BA", "Depth", "Zback"};
    if (xyz_layer) {
        for (int i = 0; i < int(std::size(kXyz)); ++i)
            if (iequals(suffix, kXyz[i])) return i;
    } else {
        for (int i = 0; i < int(std::size(kUsual)); ++i)
            if (iequals(suffix, kUsual[i])) return i;
    }
    return 10000;
}

class ExrReader final : public oiio::Reader {
  public:
    ExrReader(std::unique_ptr<Imf::MultiPartInputFile> file, std::vector<std::string> names)
        : m_file(std::move(file)) {
        const Imath::Box2i dw = m_file->header(0).dataWindow();
        m_window = dw;
        m_spec.width = int(std::clamp<int64_t>(int64_t(dw.max.x) - dw.min.x + 1, 0, INT_MAX));
        m_spec.height = int(std::clamp<int64_t>(int64_t(dw.max.y) - dw.min.y + 1, 0, INT_MAX));
        m_spec.nchannels = int(names.size());
        m_spec.floating_point = true;
        for (size_t c = 0; c < names.size(); ++c)
            if (m_spec.alpha_channel < 0 && (iequals(channel_key(names[c]).suffix, "A") ||
                                             iequals(channel_key(names[c]).suffix, "Alpha")))
                m_spec.alpha_channel = int(c);
        m_spec.channel_names = std::move(names);
    }
    const oiio::FileSpec &spec() const override { return m_spec; }
    bool read_float(float *out, std::string *error) override {
        try {
            Imf::InputPart part(*m_file, 0);
            Imf::FrameBuffer fb;
            const size_t n = size_t(m_spec.nchannels);
            for (size_t c = 0; c < n; ++c)
                fb.insert(m_spec.channel_names[c],
                          Imf::Slice::Make(Imf::FLOAT, out + c, m_window, sizeof(float) * n,
                                           sizeof(float) * n * size_t(m_spec.width)));
            part.setFrameBuffer(fb);
            part.readPixels(m_window.min.y, m_window.max.y);
        } catch (const std::exception &e) {
            *error = e.what();
            return false;
        }
        return true;
    }

  private:
    std::unique_ptr<Imf::MultiPartInputFile> m_file;
    Imath::Box2i m_window;
    oiio::FileSpec m_spec;
};

}  // namespace

std::unique_ptr<oiio::Reader> open_png(const std::string &path, std::vector<unsigned char> bytes) {
    if (bytes.size() < 33) throw Error(path + ": cannot read image: PNG file too short");
    return std::make_unique<PngReader>(path, std::move(bytes));
}

std::vector<std::string> exr_channel_order(std::vector<std::string> names) {
    std::vector<ChannelKey> keys;
    for (const std::string &n : names) keys.push_back(channel_key(n));
    for (ChannelKey &k : keys) {
        bool x = false, yz = false;
        for (const ChannelKey &o : keys)
            if (o.layer == k.layer) {
                x = x || iequals(o.suffix, "X");
                yz = yz || iequals(o.suffix, "Y") || iequals(o.suffix, "Z");
            }
        k.special = special_rank(k.suffix, x && yz);
    }
    std::sort(keys.begin(), keys.end(), [](const ChannelKey &a, const ChannelKey &b) {
        if (a.layer != b.layer) return a.layer < b.layer;
        if (a.special != b.special) return a.special < b.special;
        return a.suffix < b.suffix;
    });
    for (size_t i = 0; i < keys.size(); ++i) names[i] = keys[i].name;
    return names;
}

std::unique_ptr<oiio::Reader> open_exr(const std::string &path) {
    std::unique_ptr<Imf::MultiPartInputFile> file;
    try {
        file = std::make_unique<Imf::MultiPartInputFile>(path.c_str());
    } catch (const std::exception &e) {
        throw Error(path + ": cannot read image: " + e.what());
    }
    if (file->parts() != 1) return nullptr;
    const Imf::Header &header = file->header(0);
    if (header.hasType() && header.type().find("deep") != std::string::npos) return nullptr;
    std::vector<std::string> names;
    for (auto it = header.channels().begin(); it != header.channels().end(); ++it) {
        const Imf::Channel &ch = it.channel();
        if (ch.type == Imf::UINT || ch.xSampling != 1 || ch.ySampling != 1) return nullptr;
        // Luminance/chroma (Y, RY, BY): OpenImageIO converts those to RGB itself.
        const std::string suffix = channel_key(it.name()).suffix;
        if (iequals(suffix, "RY") || iequals(suffix, "BY")) return nullptr;
        names.push_back(it.name());
    }
    if (names.empty()) return nullptr;
    return std::make_unique<ExrReader>(std::move(file), exr_channel_order(std::move(names)));
}

}  // namespace microsculpt
