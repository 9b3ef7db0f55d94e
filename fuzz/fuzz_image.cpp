// fuzz/fuzz_image.cpp — libFuzzer target: read_image (OpenImageIO behind our checks) on
// arbitrary bytes, under an extension picked by the first byte (.png .hdr .exr .jpg .pfm),
// then the environment map built from what was read (validation, sampling tables).
#include "fuzz_support.h"
#include "scene/envmap.h"
#include "util/image_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    using namespace microsculpt;
    if (size < 1) return 0;
    static const char *kExt[] = {".png", ".hdr", ".exr", ".jpg", ".pfm"};
    std::string path =
        fuzz::scratch().write(std::string("img") + kExt[data[0] % 5], data + 1, size - 1);
    try {
        Image img = read_image(path);
        if (img.width() * size_t(img.height()) <= (size_t(1) << 22))
            EnvironmentMap env(std::move(img), 0.f, 1.f, data[0] & 8, path);
    } catch (const Error &) {
    }
    return 0;
}
