// bindings/py_image.cpp — image files from Python: read_image, write_image and write_exr
// (util/image_io.h) on float32 (H, W, C) numpy arrays, so that pipelines and the tests read
// and write exactly what the CLI does.
#include <map>

#include "py_common.h"
#include "util/atomic_file.h"
#include "util/image_io.h"

namespace microsculpt::python {

void declare_image(py::module_ &m) {
    // For the package's own files (batch's report.json): the C++ atomic write, not a copy.
    m.def(
        "_write_file_atomically",
        [](py::object path, const py::bytes &data) {
            const std::string p = path_string(path, "_write_file_atomically: path");
            const std::string bytes = data;
            without_gil([&] { write_file_atomically(p, bytes); });
        },
        py::arg("path"), py::arg("data"),
        "Writes data as the whole content of path through a temporary beside it, renamed over "
        "it at the end (util/atomic_file.h): nothing is left behind on failure.");
    m.def(
        "read_image",
        [](py::object path, bool srgb_to_linear, const std::string &layer) {
            std::string p = path_string(path, "read_image: path");
            Image image = without_gil([&] { return read_image(p, srgb_to_linear, layer); });
            return image_to_array(image);
        },
        py::arg("path"), py::arg("srgb_to_linear") = false, py::arg("layer") = "",
        "Reads an image (EXR, HDR, PNG, JPEG, ...) as a float32 (H, W, C) array; of a "
        "multi-layer EXR the beauty, or the AOV layer named by `layer` (e.g. \"albedo\"). "
        "srgb_to_linear decodes 8/16-bit colour channels.");

    m.def(
        "write_image",
        [](py::object path, py::handle image, Float exposure, bool srgb, int bits,
           const std::string &view, const std::string &ocio, const std::string &ocio_view) {
            std::string p = path_string(path, "write_image: path");
            LdrOptions opts;
            opts.view = resolve_view(view, ocio, ocio_view);  // an unknown name: Error
            Image img = array_to_image(image, "write_image: image");
            check_finite(exposure, "write_image: exposure");
            if (bits != 8 && bits != 16)
                throw py::value_error("write_image: bits must be 8 or 16, got " +
                                      std::to_string(bits));
            opts.exposure = exposure;
            opts.srgb = srgb;
            opts.bits = bits;
            without_gil([&] { write_image(p, img, opts); });
        },
        py::arg("path"), py::arg("image"), py::arg("exposure") = 0.f, py::arg("srgb") = true,
        py::arg("bits") = 8, py::arg("view") = "standard", py::arg("ocio") = "",
        py::arg("ocio_view") = "",
        "Writes a float32 (H, W[, C]) array by extension, atomically: .exr as float (no "
        "view), .png/.jpg multiplied by 2^exposure and display-encoded when srgb through "
        "`view` (standard = the sRGB curve, filmic, agx) or, when `ocio` names a config "
        "(or ocio_view is given and $OCIO is set), OpenColorIO's view `ocio_view` of its "
        "default display — the CLI's --view / --ocio / --ocio-view.");

    m.def(
        "write_exr",
        [](py::object path, py::dict layers, const std::string &pixel_type) {
            std::string p = path_string(path, "write_exr: path");
            ExrPixelType type;
            if (pixel_type == "float")
                type = ExrPixelType::Float;
            else if (pixel_type == "half")
                type = ExrPixelType::Half;
            else
                throw py::value_error("write_exr: pixel_type must be 'float' or 'half', got '" +
                                      pixel_type + "'");
            std::map<std::string, Image> images;
            for (auto item : layers) {
                std::string name = py::cast<std::string>(item.first);
                std::string what = "write_exr: layer '" + name + "'";
                if (name == "beauty") name = "";
                images[name] = array_to_image(item.second, what);
            }
            std::vector<ExrLayer> list;
            for (const auto &kv : images) list.push_back({kv.first, &kv.second});
            without_gil([&] { write_exr(p, list, type); });
        },
        py::arg("path"), py::arg("layers"), py::arg("pixel_type") = "float",
        "Writes a multi-layer OpenEXR: {'beauty': rgb, 'albedo': rgb, ...} (what render() "
        "returns with AOVs); 'beauty' (or '') becomes the R, G, B channels.");
}

}  // namespace microsculpt::python
