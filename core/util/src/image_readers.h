// core/util/src/image_readers.h — the image readers of read_image (image_io.cpp) that need
// no image library: PNG through stb_image (the libstb tinygltf already maps) and OpenEXR
// through OpenEXR (which EXR writing maps already). Both implement oiio::Reader
// (oiio_plugin.h), the interface of the OpenImageIO plugin, so read_image runs the same
// size, memory, channel and finiteness checks whichever reader opened the file, and both
// give exactly the floats OpenImageIO gives: integer codes × (1 / max code), channels in
// OpenImageIO's order, the data window's pixels. Everything else (JPEG, Radiance HDR,
// TIFF, ... and the EXR files open_exr declines) stays on the plugin.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "oiio_plugin.h"

namespace microsculpt {

/// A reader of the PNG file `path` whose bytes (checked by check_image_bytes) are `bytes`.
/// Throws Error naming `path` when stb_image cannot read the header.
std::unique_ptr<oiio::Reader> open_png(const std::string &path, std::vector<unsigned char> bytes);

/// A reader of the OpenEXR file `path` (single part, flat, HALF/FLOAT channels sampled
/// 1×1, not luminance/chroma), or nullptr when the file is none of that and OpenImageIO
/// must decide. Throws
/// Error("<path>: cannot read image: ...") when OpenEXR cannot read its header.
std::unique_ptr<oiio::Reader> open_exr(const std::string &path);

/// The OpenImageIO (2.4) order of OpenEXR channel names: by layer (the text up to the last
/// '.'), then R, G, B, Y, real, imag, A, ..., Z, Depth, Zback (any case; X, Y, Z right after
/// B in a layer that holds X and Y or Z) before other names, then by name.
std::vector<std::string> exr_channel_order(std::vector<std::string> names);

}  // namespace microsculpt
