// core/edit/src/tangent_map_io.cpp — writing baked tiles (edit/tangent_map.h): UDIM file
// names, EXR (half or float) or PNG (8 or 16 bits, linear) through util/image_io.h, every file
// to a temporary of a util/atomic_file.h AtomicFileSet, committed all or nothing (or handed
// to a caller that commits them with other files).
#include "edit/tangent_map.h"
#include "util/error.h"
#include "util/image_io.h"

namespace microsculpt {

std::string udim_path(const std::string &path, int udim) {
    std::string ext = file_extension(path);
    std::string stem = path.substr(0, path.size() - ext.size());
    return stem + "." + std::to_string(udim) + path.substr(path.size() - ext.size());
}

std::vector<std::string> write_tangent_map_into(AtomicFileSet *files, const std::string &path,
                                                const BakeResult &r, bool udim,
                                                const TangentMapWriteOptions &opts) {
    std::string ext = file_extension(path);
    if (ext != ".exr" && ext != ".png")
        throw Error(path + ": tangent maps are written as .exr or .png");
    if (opts.png_bits != 8 && opts.png_bits != 16)
        throw Error(path + ": PNG bit depth must be 8 or 16");
    if (!udim && r.tiles.size() != 1)
        throw Error(path + ": " + std::to_string(r.tiles.size()) +
                    " UDIM tiles need a UDIM output");
    // This call's tiles in a set of their own first, so that a failure leaves `files` as it
    // was (the set's destructor removes the temporaries).
    AtomicFileSet mine;
    std::vector<std::string> paths;
    for (const BakedTile &t : r.tiles) {
        const std::string p = udim ? udim_path(path, t.udim) : path;
        const std::string tmp = mine.add(p);
        try {
            if (ext == ".exr") {
                write_exr(tmp, {{"", &t.image}}, opts.exr_type);
            } else {
                LdrOptions lo;
                lo.srgb = false;
                lo.bits = opts.png_bits;
                write_ldr(tmp, t.image, lo);
            }
        } catch (const Error &e) {
            // The message names the temporary file; name the target instead.
            std::string msg = e.what();
            size_t at = msg.find(tmp);
            if (at != std::string::npos) msg.replace(at, tmp.size(), p);
            throw Error(msg);
        }
        paths.push_back(p);
    }
    for (const auto &[target, tmp] : mine.release()) files->adopt(target, tmp);
    return paths;
}

std::vector<std::string> write_tangent_map(const std::string &path, const BakeResult &r, bool udim,
                                           const TangentMapWriteOptions &opts) {
    AtomicFileSet files;
    std::vector<std::string> paths = write_tangent_map_into(&files, path, r, udim, opts);
    files.commit();
    return paths;
}

}  // namespace microsculpt
