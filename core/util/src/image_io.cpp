// core/util/src/image_io.cpp — image files in and out, and PNG/JPEG encoding in memory.
// Reading goes through our own readers for PNG (stb_image) and OpenEXR (OpenEXR;
// image_readers.h) and through OpenImageIO for every other format, always as float, with size and
// finiteness checks so that a bad file becomes one clear Error instead of a crash or a NaN
// render. Multi-layer EXR output uses OpenEXR directly (ZIP compression, channel names
// below); PNG output goes through util/png.h and JPEG output through OpenImageIO, with exposure,
// sRGB encoding, clamping and round-to-nearest quantisation done here, so OIIO only ever sees
// integer pixels; the same encoders write into memory for encode_ldr. Every file write goes through
// util/atomic_file.h (a hidden temporary beside the target, renamed over it at the end). OpenEXR
// stays private to this file and image_readers.cpp; OpenImageIO is reached only through the plugin
// of oiio_plugin.h, loaded on the first JPEG encode or read of a format other than PNG and OpenEXR
// (start-up, PNG renders and EXR environments map none of its libraries).
#include "util/image_io.h"
#include "util/limits.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>

#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfOutputFile.h>

#include "image_readers.h"
#include "oiio_plugin.h"
#include "util/atomic_file.h"
#include "util/budget.h"
#include "util/error.h"
#include "util/png.h"

namespace microsculpt {

namespace {

namespace fs = std::filesystem;

/// Library messages can span several lines and name our temporary file: make them one
/// line (lines joined by "; ") that names the target instead.
std::string one_line(std::string msg, const std::string &tmp = {}, const std::string &path = {}) {
    if (!tmp.empty()) {
        for (size_t pos = msg.find(tmp); pos != std::string::npos;
             pos = msg.find(tmp, pos + path.size()))
            msg.replace(pos, tmp.size(), path);
    }
    std::string out;
    bool pending_break = false;
    for (char c : msg) {
        if (c == '\n' || c == '\r') {
            pending_break = !out.empty();
            continue;
        }
        if (pending_break) {
            out += "; ";
            pending_break = false;
        }
        out += c;
    }
    while (!out.empty() && (out.back() == ' ' || out.back() == '\t' || out.back() == ';'))
        out.pop_back();
    return out.empty() ? std::string("unknown error") : out;
}

[[noreturn]] void throw_unsupported_format(const std::string &path, const std::string &ext) {
    if (ext.empty()) throw Error(path + ": no image file extension (use .exr, .png, .jpg)");
    throw Error(path + ": unsupported image format '" + ext + "' (use .exr, .png, .jpg)");
}

std::string size_string(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

/// EXR channel suffixes for a layer of n channels (see image_io.h).
std::vector<std::string> exr_channel_suffixes(int n) {
    switch (n) {
    case 1: return {"Y"};
    case 2: return {"U", "V"};
    case 3: return {"R", "G", "B"};
    default: return {"R", "G", "B", "A"};
    }
}

void check_writable_image(const std::string &path, const Image &img, const std::string &what) {
    if (img.empty() || img.width() <= 0 || img.height() <= 0)
        throw Error(path + ": " + what + " has no pixels");
    if (img.channels() < 1 || img.channels() > 4)
        throw Error(path + ": " + what + " has " + std::to_string(img.channels()) +
                    " channels (1 to 4 can be written)");
}

}  // namespace

std::string file_extension(const std::string &path) {
    std::string ext = fs::path(path).extension().string();
    if (ext == ".") return "";
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

// ---------------------------------------------------------------------------------------
// Reading

namespace {

/// Reads a file whose first bytes say PNG or JPEG (`radiance` false) or Radiance HDR
/// (`radiance` true) and checks its structure with check_image_bytes (image_check.cpp).
/// PNG and JPEG are checked before libpng or libjpeg sees the file: a damaged file then
/// fails with one message instead of the library's own stderr line, OIIO's leaking error
/// path, or a silently grey image. A Radiance file is checked after its declared size has
/// passed the size and memory checks (OIIO reads only its header on open, and a cut file
/// reads back as success with the rest zero): those refusals come first.
void check_file_structure(const std::string &path, bool radiance) {
    std::ifstream in(path, std::ios::binary);
    unsigned char head[4] = {};
    in.read(reinterpret_cast<char *>(head), 4);
    const bool png = in.gcount() == 4 && std::memcmp(head, "\x89PNG", 4) == 0;
    const bool jpeg = in.gcount() >= 2 && head[0] == 0xFF && head[1] == 0xD8;
    const bool hdr = in.gcount() >= 2 && head[0] == '#' && head[1] == '?';
    if (radiance ? !hdr : !(png || jpeg)) return;  // OIIO decides what it is
    in.seekg(0);
    std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                     std::istreambuf_iterator<char>());
    check_image_bytes(bytes.data(), bytes.size(), path);
}

/// The bytes of `path` when it starts with PNG's signature, checked by check_image_bytes;
/// empty otherwise.
std::vector<unsigned char> read_if_png(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    unsigned char head[8] = {};
    in.read(reinterpret_cast<char *>(head), 8);
    if (in.gcount() < 4 || std::memcmp(head, "\x89PNG", 4) != 0) return {};
    in.seekg(0);
    std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                     std::istreambuf_iterator<char>());
    check_image_bytes(bytes.data(), bytes.size(), path);
    return bytes;
}

bool starts_with_exr_magic(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    unsigned char head[4] = {};
    in.read(reinterpret_cast<char *>(head), 4);
    return in.gcount() == 4 && std::memcmp(head, "\x76\x2f\x31\x01", 4) == 0;
}

}  // namespace

Image read_image(const std::string &path, bool srgb_to_linear, const std::string &layer) {
    std::error_code ec;
    fs::file_status st = fs::status(path, ec);
    if (!fs::exists(st)) throw Error(path + ": no such file");
    if (fs::is_directory(st)) throw Error(path + ": is a directory, not an image");
    if (!fs::is_regular_file(st)) throw Error(path + ": is not a regular file");

    // The reader, by the file's first bytes: PNG through stb_image and OpenEXR through
    // OpenEXR (image_readers.h), anything else through the OpenImageIO plugin, which is
    // then loaded (straight alpha, as stored: oiio_plugin.cpp).
    // $MICROSCULPT_READ_WITH_OIIO=1 sends every file to the plugin (the tests' reference).
    std::unique_ptr<oiio::Reader> in;
    const char *force = std::getenv("MICROSCULPT_READ_WITH_OIIO");
    const bool oiio_only = force && std::strcmp(force, "1") == 0;
    std::vector<unsigned char> png = oiio_only ? std::vector<unsigned char>() : read_if_png(path);
    if (oiio_only)
        check_file_structure(path, false);
    else if (!png.empty())
        in = open_png(path, std::move(png));
    else if (starts_with_exr_magic(path))
        in = open_exr(path);
    else
        check_file_structure(path, false);
    std::string oiio_error;
    if (!in) in = oiio::plugin(path, "read image").open(path, &oiio_error);
    if (!in) throw Error(path + ": cannot read image: " + one_line(oiio_error));
    const oiio::FileSpec &spec = in->spec();
    auto channel_name = [&](int c) -> const std::string & { return spec.channel_names[size_t(c)]; };

    // Size checks before any allocation.
    if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0)
        throw Error(path + ": image has zero size (" + size_string(spec.width, spec.height) + ", " +
                    std::to_string(spec.nchannels) + " channels)");
    if (spec.width > kMaxReadImageSide || spec.height > kMaxReadImageSide ||
        int64_t(spec.width) * int64_t(spec.height) > kMaxReadImagePixels)
        throw_image_too_large(path, uint64_t(spec.width), uint64_t(spec.height));
    if (spec.depth > 1) throw Error(path + ": volume images are not supported");
    if (spec.deep) throw Error(path + ": deep images are not supported");

    // Which channels: a named layer (or the beauty of a layered file) by channel name,
    // else the first ones (at most 4).
    std::vector<int> picked;
    bool layered = false;
    for (int c = 0; c < spec.nchannels; ++c)
        layered = layered || std::string(channel_name(c)).find('.') != std::string::npos;
    if (!layer.empty() || layered) {
        auto find = [&](const std::string &name) {
            for (int c = 0; c < spec.nchannels; ++c)
                if (channel_name(c) == name) return c;
            return -1;
        };
        const std::string prefix = layer.empty() ? "" : layer + ".";
        for (int n : {4, 3, 2, 1}) {
            std::vector<int> idx;
            for (const std::string &suffix : exr_channel_suffixes(n))
                idx.push_back(find(prefix + suffix));
            if (std::find(idx.begin(), idx.end(), -1) == idx.end()) {
                picked = idx;
                break;
            }
        }
        if (picked.empty()) {
            std::set<std::string> names;
            for (int c = 0; c < spec.nchannels; ++c) {
                std::string ch = channel_name(c);
                size_t dot = ch.rfind('.');
                names.insert(dot == std::string::npos ? "\"\" (beauty)" : ch.substr(0, dot));
            }
            std::string list;
            for (const std::string &n : names) list += (list.empty() ? "" : ", ") + n;
            throw Error(path + ": no layer '" + layer + "' (layers: " + list + ")");
        }
    } else {
        for (int c = 0; c < std::min(spec.nchannels, 4); ++c) picked.push_back(c);
        if (spec.nchannels > 4)
            warning(path + ": image has " + std::to_string(spec.nchannels) +
                    " channels; reading the first 4");
    }
    const int channels = int(picked.size());
    // The file's channels as float plus the picked ones, before anything is allocated.
    check_memory_budget(uint64_t(spec.width) * uint64_t(spec.height),
                        uint64_t(spec.nchannels + channels) * sizeof(Float),
                        path + ": image of " + size_string(spec.width, spec.height) + " texels");
    // A file far too small for the size it declares is a truncated or hostile header:
    // refused before the decoder fills gigabytes from a few bytes. No format read here
    // packs more than ~1 100 pixels into a byte (deflate's limit), far below this bound.
    constexpr uint64_t kMaxPixelsPerFileByte = 32768;
    std::error_code size_error;
    const uint64_t file_bytes = uint64_t(fs::file_size(path, size_error));
    if (!size_error &&
        uint64_t(spec.width) * uint64_t(spec.height) > (file_bytes + 1) * kMaxPixelsPerFileByte)
        throw Error(path + ": declares " + size_string(spec.width, spec.height) +
                    " pixels but holds only " + std::to_string(file_bytes) +
                    " bytes (truncated or corrupt)");
    check_file_structure(path, true);

    std::vector<Float> all(size_t(spec.width) * size_t(spec.height) * size_t(spec.nchannels));
    if (!in->read_float(all.data(), &oiio_error))
        throw Error(path + ": cannot read image: " + one_line(oiio_error));
    Image img(spec.width, spec.height, channels);
    for (size_t p = 0, np = size_t(spec.width) * size_t(spec.height); p < np; ++p)
        for (int c = 0; c < channels; ++c)
            img.data()[p * size_t(channels) + size_t(c)] =
                all[p * size_t(spec.nchannels) + size_t(picked[size_t(c)])];

    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x)
            for (int c = 0; c < channels; ++c)
                if (!std::isfinite(img.at(x, y, c)))
                    throw Error(path + ": pixel (" + std::to_string(x) + ", " + std::to_string(y) +
                                ") is not finite");

    // sRGB decoding applies to integer (8/16-bit) data only: float data in a file is
    // linear already. Alpha (channel 1 of grey+alpha, channel 3 of RGBA) stays linear.
    if (srgb_to_linear && !spec.floating_point) {
        const int colour = channels == 2 ? 1 : std::min(channels, 3);
        for (int y = 0; y < img.height(); ++y)
            for (int x = 0; x < img.width(); ++x)
                for (int c = 0; c < colour; ++c)
                    if (c != spec.alpha_channel)
                        img.at(x, y, c) = microsculpt::srgb_to_linear(img.at(x, y, c));
    }
    return img;
}

// ---------------------------------------------------------------------------------------
// Writing

void write_exr(const std::string &path, const std::vector<ExrLayer> &layers, ExrPixelType type) {
    if (layers.empty()) throw Error(path + ": no layers to write");

    // Validate everything before the file is created.
    std::set<std::string> names;
    const Image *first = nullptr;
    std::string first_name;
    for (const ExrLayer &layer : layers) {
        const std::string what =
            layer.name.empty() ? std::string("beauty layer") : "layer '" + layer.name + "'";
        if (!layer.image) throw Error(path + ": " + what + " has no image");
        check_writable_image(path, *layer.image, what);
        if (!names.insert(layer.name).second) throw Error(path + ": duplicate " + what);
        if (!first) {
            first = layer.image;
            first_name = what;
        } else if (layer.image->width() != first->width() ||
                   layer.image->height() != first->height()) {
            throw Error(path + ": " + what + " is " +
                        size_string(layer.image->width(), layer.image->height()) + " but " +
                        first_name + " is " + size_string(first->width(), first->height()) +
                        " (all layers must have the same size)");
        }
    }
    const int w = first->width(), h = first->height();
    const Imf::PixelType pixel_type = type == ExrPixelType::Half ? Imf::HALF : Imf::FLOAT;

    write_atomically(path, [&](const std::string &tmp) {
        try {
            Imf::Header header(w, h);
            header.compression() = Imf::ZIP_COMPRESSION;
            Imf::FrameBuffer frame_buffer;
            // Half pixels are converted up front into buffers with the image's own
            // layout.
            std::vector<std::vector<Imath::half>> half_pixels(layers.size());
            for (size_t i = 0; i < layers.size(); ++i) {
                const Image &img = *layers[i].image;
                const int n = img.channels();
                char *base;
                size_t elem;
                if (pixel_type == Imf::HALF) {
                    half_pixels[i].reserve(img.data().size());
                    for (Float v : img.data()) half_pixels[i].push_back(Imath::half(v));
                    base = reinterpret_cast<char *>(half_pixels[i].data());
                    elem = sizeof(Imath::half);
                } else {
                    // OpenEXR only reads through the slice pointer when writing.
                    base = const_cast<char *>(reinterpret_cast<const char *>(img.data().data()));
                    elem = sizeof(float);
                }
                const std::string prefix = layers[i].name.empty() ? "" : layers[i].name + ".";
                const std::vector<std::string> suffixes = exr_channel_suffixes(n);
                for (int c = 0; c < n; ++c) {
                    const std::string name = prefix + suffixes[size_t(c)];
                    header.channels().insert(name, Imf::Channel(pixel_type));
                    frame_buffer.insert(
                        name, Imf::Slice(pixel_type, base + size_t(c) * elem, elem * size_t(n),
                                         elem * size_t(n) * size_t(w)));
                }
            }
            Imf::OutputFile file(tmp.c_str(), header);
            file.setFrameBuffer(frame_buffer);
            file.writePixels(h);
        } catch (const std::exception &e) {
            throw Error(path + ": cannot write OpenEXR file: " + one_line(e.what(), tmp, path));
        }
    });
}

namespace {

/// What write_ldr refuses before anything is written: the format, the image, the bit
/// depth and the exposure.
void check_ldr_request(const std::string &path, const std::string &ext, const Image &image,
                       const LdrOptions &opts) {
    const bool jpeg = ext == ".jpg" || ext == ".jpeg";
    if (ext != ".png" && !jpeg) throw_unsupported_format(path, ext);
    check_writable_image(path, image, "image");
    if (!jpeg && opts.bits != 8 && opts.bits != 16)
        throw Error(path + ": PNG bit depth must be 8 or 16 (got " + std::to_string(opts.bits) +
                    ")");
    if (!std::isfinite(opts.exposure))
        throw Error(path + ": exposure must be a finite number of stops");
}

/// write_ldr's encoding of `image` as the format of `ext` into `file` (a path whose
/// extension picks the format), or into `memory` when one is given; errors name `path`.
/// Exposure and sRGB are applied here and OIIO only ever sees integer codes.
void encode_ldr_to(const std::string &path, const std::string &ext, const std::string &file,
                   std::vector<unsigned char> *memory, const Image &image, const LdrOptions &opts) {
    check_ldr_request(path, ext, image, opts);
    const bool jpeg = ext == ".jpg" || ext == ".jpeg";

    // Channel layout: grey+alpha (2) and RGBA (4) have alpha last; JPEG drops alpha.
    const int bits = jpeg ? 8 : opts.bits;
    const int in_channels = image.channels();
    const bool has_alpha = in_channels == 2 || in_channels == 4;
    const int colour = has_alpha ? in_channels - 1 : in_channels;
    const int out_channels = jpeg && has_alpha ? colour : in_channels;
    const bool write_alpha = out_channels > colour;
    const Float scale = std::exp2(opts.exposure);
    const Float max_code = bits == 8 ? 255.f : 65535.f;

    // Exposure and sRGB for colour only; clamp to [0,1] (NaN → 0); round to nearest.
    const size_t npixels = size_t(image.width()) * size_t(image.height());
    std::vector<uint16_t> codes(npixels * size_t(out_channels));
    const std::vector<Float> src =
        to_display(image.data(), in_channels, scale, opts.srgb, opts.view, path);
    for (size_t p = 0; p < npixels; ++p) {
        for (int c = 0; c < out_channels; ++c) {
            const bool is_alpha = write_alpha && c == out_channels - 1;
            const Float v = src[p * size_t(in_channels) + size_t(is_alpha ? in_channels - 1 : c)];
            uint16_t code = 0;
            if (v >= 1.f)
                code = uint16_t(max_code);
            else if (v > 0.f)
                code = uint16_t(v * max_code + 0.5f);
            codes[p * size_t(out_channels) + size_t(c)] = code;
        }
    }
    std::vector<uint8_t> codes8;
    if (bits == 8) codes8.assign(codes.begin(), codes.end());
    const void *pixels = bits == 8 ? static_cast<const void *>(codes8.data())
                                   : static_cast<const void *>(codes.data());
    if (!jpeg) {
        // PNG: our own encoder (util/png.h), so no image library is loaded.
        PngCodes png{image.width(), image.height(), out_channels, bits, pixels};
        PngEncodeOptions png_opts;
        png_opts.colour = opts.srgb ? PngColour::Srgb : PngColour::Linear;
        std::vector<unsigned char> bytes = encode_png(png, png_opts, path);
        if (memory)
            *memory = std::move(bytes);
        else
            try {
                write_file_bytes(file, bytes.data(), bytes.size());
            } catch (const Error &e) {
                throw Error(one_line(e.what(), file, path));  // name the target
            }
        return;
    }
    oiio::LdrCodes ldr;
    ldr.width = image.width();
    ldr.height = image.height();
    ldr.channels = out_channels;
    ldr.bits = bits;
    ldr.pixels = pixels;
    ldr.alpha = write_alpha;
    ldr.srgb = opts.srgb;
    ldr.jpeg = true;
    std::string error;
    if (!oiio::plugin(path, "write image").encode(file, memory, ldr, &error))
        throw Error(path + ": cannot write image: " + one_line(error, file, path));
}

}  // namespace

void write_ldr(const std::string &path, const Image &image, const LdrOptions &opts) {
    const std::string ext = file_extension(path);
    // Checked before a temporary exists, so a refused image leaves nothing behind.
    check_ldr_request(path, ext, image, opts);
    write_atomically(
        path, [&](const std::string &tmp) { encode_ldr_to(path, ext, tmp, nullptr, image, opts); });
}

std::vector<unsigned char> encode_ldr(const Image &image, const std::string &ext,
                                      const LdrOptions &opts, const std::string &name) {
    const std::string e = file_extension("x" + ext);
    std::vector<unsigned char> memory;
    encode_ldr_to(name, e, "memory" + e, &memory, image, opts);
    return memory;
}

void write_image(const std::string &path, const Image &image, const LdrOptions &opts) {
    const std::string ext = file_extension(path);
    if (ext == ".exr")
        write_exr(path, {ExrLayer{"", &image}}, ExrPixelType::Float);
    else if (ext == ".png" || ext == ".jpg" || ext == ".jpeg")
        write_ldr(path, image, opts);
    else
        throw_unsupported_format(path, ext);
}

}  // namespace microsculpt
