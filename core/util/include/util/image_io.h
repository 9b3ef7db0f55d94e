// util/image_io.h — reading and writing images.
//
// Reading: PNG through stb_image, OpenEXR through OpenEXR, everything else (JPEG, Radiance
// .hdr, TIFF, ...) through OpenImageIO, loaded on first use; the floats are the ones
// OpenImageIO gives for every format ($MICROSCULPT_READ_WITH_OIIO=1 sends every read to
// OpenImageIO, the reference of tests/core/test_image_readers.cpp). The result
// is float and linear for HDR formats; 8/16-bit formats are returned as stored,
// normalised to [0,1] (the caller decides whether that data is sRGB-encoded:
// `read_image(path, /*srgb_to_linear=*/true)` decodes).
//
// Writing is ATOMIC (util/atomic_file.h): the data goes to a temporary file beside the
// target, which is renamed over it only when complete, so a failure never leaves half a file.
//  - write_exr: one OpenEXR file with named layers. The layer named "" (beauty) is
//    written as channels R, G, B (A); any other layer L as L.R, L.G, L.B (or L.Y for one
//    channel; L.X L.Y L.Z are not used). Half or float pixels.
//    In full, by channel count: 1 → Y, 2 → U, V, 3 → R, G, B, 4 → R, G, B, A, each
//    prefixed with "L." for layer L (no prefix for the beauty). All layers must have the
//    same size; names must be unique; ZIP compression.
//  - write_ldr: PNG (util/png.h, tagged sRGB or linear) or JPEG (through OpenImageIO), from
//    the extension; the image is
//    multiplied by 2^exposure and encoded through the view transform (default: the sRGB
//    curve; util/view_transform.h) when `srgb` is true,
//    clamped to [0,1] and rounded to the nearest code; PNG may be 8 or 16 bit, JPEG is
//    8-bit quality 95. Alpha (the last channel of 2- and 4-channel images) is straight,
//    gets no exposure or sRGB, and is dropped for JPEG.
// Every failure throws microsculpt::Error naming the file.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "util/image.h"
#include "util/view_transform.h"

namespace microsculpt {

/// Reads any image OpenImageIO can read (PNG and OpenEXR without it). Throws Error("<path>:
/// <reason>") on failure, and also when any value is NaN or infinite ("<path>: pixel (x, y) is not
/// finite"). srgb_to_linear decodes the colour channels (not alpha) of integer (8/16-bit) data and
/// leaves float data alone. Alpha is read straight (not premultiplied). `layer` names an
/// EXR layer written by write_exr (its L.R/L.G/L.B[/L.A], L.U/L.V or L.Y channels, picked
/// by name; "" = the beauty R, G, B[, A]); a file whose channel names contain a '.' (a
/// layered EXR) also gives its beauty by name when no layer is asked for; Error when the
/// layer is absent (the message lists the layers). Other files with more than 4 channels
/// give their first 4, with a warning. Sizes above the read limits of util/limits.h are
/// refused.
Image read_image(const std::string &path, bool srgb_to_linear = false,
                 const std::string &layer = "");

struct ExrLayer {
    std::string name;  ///< "" for the beauty layer
    const Image *image = nullptr;
};
enum class ExrPixelType { Half, Float };
void write_exr(const std::string &path, const std::vector<ExrLayer> &layers,
               ExrPixelType type = ExrPixelType::Float);

struct LdrOptions {
    Float exposure = 0;  ///< stops: the image is multiplied by 2^exposure
    bool srgb = true;    ///< encode with the sRGB curve (false: store linear values)
    int bits = 8;        ///< 8 or 16 (PNG); JPEG is always 8
    ViewTransform view;  ///< display view after exposure (util/view_transform.h; srgb only)
};
void write_ldr(const std::string &path, const Image &image, const LdrOptions &opts = {});
/// The bytes write_ldr would write to a file with extension `ext` (".png", ".jpg",
/// ".jpeg"), encoded in memory: same quantisation, same encoder, same bytes. `name` names
/// the image in errors.
std::vector<unsigned char> encode_ldr(const Image &image, const std::string &ext,
                                      const LdrOptions &opts = {},
                                      const std::string &name = "image");

/// Checks the structure of PNG, JPEG and Radiance HDR bytes before a decoder sees them
/// (other formats pass; image_check.cpp): a PNG's chunks (lengths inside the data, CRCs,
/// IHDR first and valid, IEND last) and its inflated image data (every row of every pass,
/// filter bytes 0..4, nothing more), a JPEG's markers (segments inside the data, image
/// data ending in an end-of-image marker), an HDR file's header, resolution line and
/// scanline packets (each scanline exactly its width). Decoders accept some of these
/// damaged files silently (stb_image and libjpeg fill a cut JPEG with grey, OIIO zeroes
/// the rest of a cut HDR) or print their own lines; this gives one
/// Error("<name>: ...") instead. A PNG larger than kMaxReadImageSide per side or
/// kMaxReadImagePixels (util/limits.h) is refused.
void check_image_bytes(const unsigned char *bytes, size_t size, const std::string &name);
/// The one message for an image whose declared size is above the read limits of
/// util/limits.h (read_image and check_image_bytes both throw it).
[[noreturn]] void throw_image_too_large(const std::string &name, uint64_t width, uint64_t height);

/// Writes by extension: .exr → write_exr (beauty only), .png/.jpg/.jpeg → write_ldr.
void write_image(const std::string &path, const Image &image, const LdrOptions &opts = {});

/// Lower-case extension of a path including the dot (".exr"), or "".
std::string file_extension(const std::string &path);

}  // namespace microsculpt
