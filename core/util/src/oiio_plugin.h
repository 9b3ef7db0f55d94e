// core/util/src/oiio_plugin.h — the interface between microsculpt_util and its OpenImageIO
// plugin (libmicrosculpt_oiio.so, oiio_plugin.cpp), which util loads with dlopen the first
// time a JPEG is encoded or a file other than PNG and OpenEXR is read (oiio_loader.cpp;
// PNG and EXR have readers of their own, image_readers.h, and PNG a writer, util/png.h), so
// that a process that never touches such a file never maps OpenImageIO's ~250 libraries.
// Its Reader interface is also the one those own readers implement.
// Conventions: the plugin only calls OpenImageIO — every check, message and conversion
// stays in image_io.cpp; errors come back as OIIO's raw text (image_io.cpp makes them one
// line); both sides are built by the same compiler in the same tree, so the interface may
// pass std types. Bump kOiioPluginVersion when any declaration here changes.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace microsculpt::oiio {

constexpr int kOiioPluginVersion = 1;

/// What read_image needs to know of a file before it allocates anything (OIIO's ImageSpec
/// of subimage 0, mip level 0).
struct FileSpec {
    int width = 0, height = 0, depth = 1, nchannels = 0;
    bool deep = false;
    bool floating_point = false;  ///< the file stores float or half data
    int alpha_channel = -1;
    std::vector<std::string> channel_names;
};

/// An open file (OIIO::ImageInput, opened with straight alpha).
class Reader {
  public:
    virtual ~Reader() = default;
    virtual const FileSpec &spec() const = 0;
    /// All channels of the whole image as float, interleaved; false with `*error` set.
    virtual bool read_float(float *out, std::string *error) = 0;
};

/// Integer codes ready for a PNG or JPEG encoder (image_io.cpp quantises).
struct LdrCodes {
    int width = 0, height = 0, channels = 0;  ///< channels 1 (Y), 2 (YA), 3 (RGB), 4 (RGBA)
    int bits = 8;                             ///< 8 or 16
    const void *pixels = nullptr;             ///< uint8_t or uint16_t, interleaved, top row first
    bool alpha = false;                       ///< the last channel is straight alpha
    bool srgb = true;                         ///< tagged sRGB (else Linear)
    bool jpeg = false;                        ///< quality 95
};

struct Plugin {
    int version = kOiioPluginVersion;
    /// Opens `path`; nullptr with `*error` set (OIIO::geterror()) when it cannot.
    std::unique_ptr<Reader> (*open)(const std::string &path, std::string *error) = nullptr;
    /// Encodes `codes` in the format named by `file`'s extension, into the file `file` or,
    /// when `memory` is given, into `*memory`. false with `*error` set.
    bool (*encode)(const std::string &file, std::vector<unsigned char> *memory,
                   const LdrCodes &codes, std::string *error) = nullptr;
};

/// The plugin's one exported symbol (extern "C", name kEntryPoint).
using EntryPoint = const Plugin *(*)();
constexpr const char *kEntryPoint = "microsculpt_oiio_plugin";

/// The loaded plugin (oiio_loader.cpp): loaded once, on first call, thread-safe. Throws
/// Error("<name>: cannot <what>: ...") when the plugin cannot be found or loaded.
const Plugin &plugin(const std::string &name, const char *what);

}  // namespace microsculpt::oiio
