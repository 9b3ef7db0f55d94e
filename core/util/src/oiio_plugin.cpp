// core/util/src/oiio_plugin.cpp — libmicrosculpt_oiio.so: the only code that calls
// OpenImageIO, built as a module that microsculpt_util dlopens on first use (oiio_plugin.h
// says why and what crosses the boundary). It opens files for read_image and encodes the
// integer codes of write_ldr/encode_ldr; it checks nothing itself. Links OpenImageIO only
// (never microsculpt_util: the plugin must not carry a second copy of util's state).
#include "oiio_plugin.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

namespace microsculpt::oiio {

namespace {

class OiioReader final : public Reader {
  public:
    explicit OiioReader(std::unique_ptr<OIIO::ImageInput> in) : m_in(std::move(in)) {
        const OIIO::ImageSpec &s = m_in->spec();
        m_spec.width = s.width;
        m_spec.height = s.height;
        m_spec.depth = s.depth;
        m_spec.nchannels = s.nchannels;
        m_spec.deep = s.deep;
        m_spec.floating_point = s.format.is_floating_point();
        m_spec.alpha_channel = s.alpha_channel;
        for (int c = 0; c < s.nchannels; ++c) m_spec.channel_names.push_back(s.channel_name(c));
    }
    const FileSpec &spec() const override { return m_spec; }
    bool read_float(float *out, std::string *error) override {
        if (!m_in->read_image(0, 0, 0, m_spec.nchannels, OIIO::TypeDesc::FLOAT, out)) {
            *error = m_in->geterror();
            return false;
        }
        m_in->close();
        return true;
    }

  private:
    std::unique_ptr<OIIO::ImageInput> m_in;
    FileSpec m_spec;
};

std::unique_ptr<Reader> open_file(const std::string &path, std::string *error) {
    // Keep straight (unassociated) alpha as stored: glTF textures and PNGs use it, and
    // OIIO would otherwise premultiply on read.
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    auto in = OIIO::ImageInput::open(path, &config);
    if (!in) {
        *error = OIIO::geterror();
        return nullptr;
    }
    return std::make_unique<OiioReader>(std::move(in));
}

bool encode(const std::string &file, std::vector<unsigned char> *memory, const LdrCodes &codes,
            std::string *error) {
    OIIO::Filesystem::IOVecOutput vec;
    OIIO::Filesystem::IOProxy *proxy = memory ? &vec : nullptr;
    auto fail = [&](const std::string &msg) {
        *error = msg;
        return false;
    };
    auto out = OIIO::ImageOutput::create(file, proxy);
    if (!out) return fail(OIIO::geterror());
    const OIIO::TypeDesc format = codes.bits == 8 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::UINT16;
    OIIO::ImageSpec spec(codes.width, codes.height, codes.channels, format);
    switch (codes.channels) {
    case 1: spec.channelnames = {"Y"}; break;
    case 2: spec.channelnames = {"Y", "A"}; break;
    case 3: spec.channelnames = {"R", "G", "B"}; break;
    default: spec.channelnames = {"R", "G", "B", "A"}; break;
    }
    spec.alpha_channel = codes.alpha ? codes.channels - 1 : -1;
    // Our alpha is straight: stop OIIO from un-premultiplying it.
    if (codes.alpha) spec.attribute("oiio:UnassociatedAlpha", 1);
    spec.attribute("oiio:ColorSpace", codes.srgb ? "sRGB" : "Linear");
    if (codes.jpeg) spec.attribute("Compression", "jpeg:95");
    if (!out->open(file, spec)) return fail(out->geterror());
    if (!out->write_image(format, codes.pixels)) return fail(out->geterror());
    if (!out->close()) return fail(out->geterror());
    if (memory) *memory = std::move(vec.buffer());
    return true;
}

const Plugin kPlugin{kOiioPluginVersion, &open_file, &encode};

}  // namespace

}  // namespace microsculpt::oiio

extern "C" __attribute__((visibility("default"))) const microsculpt::oiio::Plugin *
microsculpt_oiio_plugin() {
    return &microsculpt::oiio::kPlugin;
}
