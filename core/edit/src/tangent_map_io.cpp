// core/edit/src/tangent_map_io.cpp — writing baked tiles (edit/tangent_map.h): UDIM file
// names, EXR (half or float) or PNG (8 or 16 bits, linear) through util/image_io.h, every file
// to a temporary first and renamed only when all succeeded (or handed to a caller that
// commits them with other files).
#include "edit/tangent_map.h"
#include "util/error.h"
#include "util/image_io.h"

namespace microsculpt {

std::string udim_path(const std::string &path, int udim) {
    std::string ext = file_extension(path);
    std::string stem = path.substr(0, path.size() - ext.size());
    return stem + "." + std::to_string(udim) + path.substr(path.size() - ext.size());
}

std::vector<std::pair<std::string, std::string>> write_tangent_map_uncommitted(
    const std::string &path, const BakeResult &r, bool udim, const TangentMapWriteOptions &opts) {
    std::string ext = file_extension(path);
    if (ext != ".exr" && ext != ".png")
        throw Error(path + ": tangent maps are written as .exr or .png");
    if (opts.png_bits != 8 && opts.png_bits != 16)
        throw Error(path + ": PNG bit depth must be 8 or 16");
    if (!udim && r.tiles.size() != 1)
        throw Error(path + ": " + std::to_string(r.tiles.size()) +
                    " UDIM tiles need a UDIM output");
    std::vector<std::string> paths, temps;
    try {
        for (const BakedTile &t : r.tiles) {
            std::string p = udim ? udim_path(path, t.udim) : path;
            std::string tmp = make_temp_path(p);
            temps.push_back(tmp);
            paths.push_back(p);
            if (ext == ".exr") {
                write_exr(tmp, {{"", &t.image}}, opts.exr_type);
            } else {
                LdrOptions lo;
                lo.srgb = false;
                lo.bits = opts.png_bits;
                write_ldr(tmp, t.image, lo);
            }
        }
    } catch (const Error &e) {
        for (const std::string &t : temps) discard_temp_file(t);
        // The message names the temporary file; name the target instead.
        std::string msg = e.what();
        if (!temps.empty()) {
            size_t at = msg.find(temps.back());
            if (at != std::string::npos) msg.replace(at, temps.back().size(), paths.back());
        }
        throw Error(msg);
    }
    std::vector<std::pair<std::string, std::string>> out;
    for (size_t i = 0; i < temps.size(); ++i) out.emplace_back(paths[i], temps[i]);
    return out;
}

std::vector<std::string> write_tangent_map(const std::string &path, const BakeResult &r, bool udim,
                                           const TangentMapWriteOptions &opts) {
    std::vector<std::pair<std::string, std::string>> files =
        write_tangent_map_uncommitted(path, r, udim, opts);
    std::vector<std::string> paths;
    for (const auto &[target, tmp] : files) {
        commit_temp_file(tmp, target);
        paths.push_back(target);
    }
    return paths;
}

}  // namespace microsculpt
