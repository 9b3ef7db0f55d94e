// bindings/py_common.cpp — the shared helpers of the Python module: the warning queue
// behind without_gil(), argument checks with ValueError/TypeError messages, and the
// conversions between numpy arrays and vertex data or images (py_common.h).
#include "py_common.h"

#include <cstring>
#include <mutex>
#include <sstream>

#include "util/error.h"

namespace microsculpt::python {

namespace {

std::mutex g_warnings_mutex;
std::vector<std::string> g_warnings;
PyObject *g_warning_category = nullptr;

std::vector<std::string> take_warnings() {
    std::lock_guard<std::mutex> lock(g_warnings_mutex);
    std::vector<std::string> out;
    out.swap(g_warnings);
    return out;
}

/// "float64 array of shape (3, 4)" / "list" for messages.
std::string describe(py::handle obj) {
    if (py::isinstance<py::array>(obj)) {
        py::array a = py::reinterpret_borrow<py::array>(obj);
        std::string shape = "(";
        for (py::ssize_t i = 0; i < a.ndim(); ++i)
            shape += (i ? ", " : "") + std::to_string(a.shape(i));
        shape += a.ndim() == 1 ? ",)" : ")";
        return py::str(obj.attr("dtype")).cast<std::string>() + " array of shape " + shape;
    }
    return Py_TYPE(obj.ptr())->tp_name;
}

std::string expected_shape(size_t n, int channels) {
    return channels == 0 ? "(" + std::to_string(n) + ",)"
                         : "(" + std::to_string(n) + ", " + std::to_string(channels) + ")";
}

}  // namespace

void install_warning_queue(py::module_ &m) {
    g_warning_category = PyErr_NewExceptionWithDoc(
        "microsculpt._core.MicrosculptWarning",
        "Warnings of the microsculpt library (loader, brush, ...).", PyExc_UserWarning, nullptr);
    if (!g_warning_category) throw py::error_already_set();
    m.attr("MicrosculptWarning") = py::handle(g_warning_category);
    set_warning_sink([](const std::string &msg) {
        std::lock_guard<std::mutex> lock(g_warnings_mutex);
        g_warnings.push_back(msg);
    });
}

void flush_warnings() {
    for (const std::string &msg : take_warnings())
        if (PyErr_WarnEx(g_warning_category, msg.c_str(), 1) != 0) {
            flush_warnings_noexcept();
            throw py::error_already_set();
        }
}

void flush_warnings_noexcept() {
    for (const std::string &msg : take_warnings()) {
        // Keep an exception raised earlier in flight: the warning gives way.
        PyObject *type, *value, *traceback;
        PyErr_Fetch(&type, &value, &traceback);
        if (PyErr_WarnEx(g_warning_category, msg.c_str(), 1) != 0) PyErr_Clear();
        PyErr_Restore(type, value, traceback);
    }
}

void discard_warnings() { take_warnings(); }

Float check_finite(Float v, const std::string &what) {
    if (!std::isfinite(v))
        throw py::value_error(what + ": must be finite, got " + std::to_string(v));
    return v;
}

Vec3f check_finite(const Vec3f &v, const std::string &what) {
    if (!is_finite(v)) throw py::value_error(what + ": must be three finite numbers");
    return v;
}

Float check_range(Float v, Float lo, Float hi, const std::string &what) {
    check_finite(v, what);
    if (v < lo || v > hi) {
        std::ostringstream msg;
        msg << what << ": must be in [" << lo << ", " << hi << "], got " << v;
        throw py::value_error(msg.str());
    }
    return v;
}

std::string path_string(py::handle obj, const std::string &what) {
    if (py::isinstance<py::str>(obj)) return obj.cast<std::string>();
    py::object fspath = py::module_::import("os").attr("fspath");
    try {
        py::object p = fspath(obj);
        if (py::isinstance<py::str>(p)) return p.cast<std::string>();
        if (py::isinstance<py::bytes>(p)) return p.cast<std::string>();
    } catch (py::error_already_set &e) {
        if (!e.matches(PyExc_TypeError)) throw;
    }
    throw py::type_error(what + ": expected a path (str or os.PathLike), got " + describe(obj));
}

py::array_t<float> float_array(const float *data, const std::vector<py::ssize_t> &shape) {
    py::array_t<float> a(shape);
    size_t count = 1;
    for (py::ssize_t s : shape) count *= size_t(s);
    if (count) std::memcpy(a.mutable_data(), data, count * sizeof(float));
    a.attr("flags").attr("writeable") = false;
    return a;
}

py::array_t<float> image_to_array(const Image &image) {
    return float_array(image.data().data(), {image.height(), image.width(), image.channels()});
}

py::array_t<float> scalars_to_array(const std::vector<Float> &v) {
    return float_array(v.data(), {py::ssize_t(v.size())});
}

/// The float32 check shared by checked_array and array_to_image.
static py::array_t<float> float32_array(py::handle obj, const std::string &what,
                                        const std::string &expected) {
    if (!py::isinstance<py::array>(obj))
        throw py::type_error(what + ": expected a numpy.ndarray of dtype float32 and shape " +
                             expected + ", got " + describe(obj));
    if (!py::isinstance<py::array_t<float>>(obj))
        throw py::type_error(what + ": expected dtype float32, got " + describe(obj) +
                             " (convert with .astype(numpy.float32))");
    return py::reinterpret_borrow<py::array_t<float>>(obj);
}

std::vector<float> checked_array(py::handle obj, size_t n, int channels, const std::string &what) {
    const std::string expected = expected_shape(n, channels);
    py::array_t<float> a = float32_array(obj, what, expected);
    const py::ssize_t ndim = channels == 0 ? 1 : 2;
    if (a.ndim() != ndim || size_t(a.shape(0)) != n || (channels > 0 && a.shape(1) != channels))
        throw py::value_error(what + ": expected shape " + expected + ", got " + describe(obj));
    const size_t c = channels == 0 ? 1 : size_t(channels);
    std::vector<float> out(n * c);
    // Strided reads: any memory layout is accepted.
    const char *base = reinterpret_cast<const char *>(a.data());
    const py::ssize_t s0 = a.strides(0), s1 = ndim == 2 ? a.strides(1) : 0;
    for (size_t i = 0; i < n; ++i)
        for (size_t k = 0; k < c; ++k) {
            float v;
            std::memcpy(&v, base + py::ssize_t(i) * s0 + py::ssize_t(k) * s1, sizeof v);
            if (!std::isfinite(v))
                throw py::value_error(what + "[" + std::to_string(i) +
                                      (channels ? ", " + std::to_string(k) : "") +
                                      "]: value is not finite");
            out[i * c + k] = v;
        }
    return out;
}

Image array_to_image(py::handle obj, const std::string &what) {
    py::array_t<float> a = float32_array(obj, what, "(H, W, C)");
    if ((a.ndim() != 2 && a.ndim() != 3) || a.shape(0) < 1 || a.shape(1) < 1 ||
        (a.ndim() == 3 && (a.shape(2) < 1 || a.shape(2) > 4)))
        throw py::value_error(what +
                              ": expected shape (H, W) or (H, W, C) with C in 1..4, "
                              "got " +
                              describe(obj));
    const int h = int(a.shape(0)), w = int(a.shape(1));
    const int c = a.ndim() == 3 ? int(a.shape(2)) : 1;
    Image image(w, h, c);
    const char *base = reinterpret_cast<const char *>(a.data());
    const py::ssize_t s0 = a.strides(0), s1 = a.strides(1), s2 = a.ndim() == 3 ? a.strides(2) : 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int k = 0; k < c; ++k) {
                float v;
                std::memcpy(&v, base + y * s0 + x * s1 + k * s2, sizeof v);
                if (!std::isfinite(v))
                    throw py::value_error(what + ": pixel (" + std::to_string(x) + ", " +
                                          std::to_string(y) + ") is not finite");
                image.at(x, y, k) = v;
            }
    return image;
}

size_t list_index(py::ssize_t i, size_t size, const char *kind) {
    py::ssize_t n = py::ssize_t(size);
    if (i < 0) i += n;
    if (i < 0 || i >= n)
        throw py::index_error(std::string(kind) + " index out of range (the scene has " +
                              std::to_string(size) + ")");
    return size_t(i);
}

}  // namespace microsculpt::python
