// bindings/py_common.h — what every py_*.cpp of the `microsculpt._core` module shares.
//
// Conventions of the Python API (DESIGN §8, STYLE §3 "Bindings"):
//  - Small vectors (Vec2f, Vec3f, Vec4f, Color3f) cross the boundary as tuples of floats
//    and are accepted from any sequence of the right length (tuple, list, numpy array).
//  - Vertex data, fields and images cross as float32 numpy arrays shaped (N, C) or
//    (H, W, C). Arrays handed to Python are fresh read-only copies (writing into one would
//    not reach the scene); arrays taken from Python are checked for type, dtype, shape and
//    finite values before anything is changed, so a failed call leaves the scene as it was.
//  - Elements of a scene (meshes, materials, lights, cameras) are SceneItem handles: a
//    shared reference to the scene plus an index, checked at every access, so no Python
//    object ever points into a vector that has since grown or shrunk. Free-standing values
//    (Light.point(), Camera.look_at()) own their value until they are put into a scene.
//  - Every call into the library that may take long or emit warnings runs through
//    without_gil(): the GIL is released, warnings are queued by the library's sink and
//    raised as microsculpt.MicrosculptWarning when the call returns (never from a worker
//    thread), and microsculpt::Error becomes microsculpt.Error (module.cpp).
// pybind11 2.10 (Debian) with numpy 2: py::dtype::itemsize() and py::array::itemsize()
// read numpy 1's descriptor layout and are wrong under numpy 2, so the bindings only use
// py::array_t<T> (whose itemsize is sizeof(T)), ndim/shape/strides/data and dtype
// equivalence checks (numpy C-API calls), which are right under both.
#pragma once

#include <cmath>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "scene/scene.h"
#include "util/image.h"
#include "util/math.h"

namespace py = pybind11;

// ---- glm vectors <-> tuples ------------------------------------------------------------

namespace pybind11::detail {

template <glm::length_t L, glm::qualifier Q>
struct type_caster<glm::vec<L, float, Q>> {
    using Vec = glm::vec<L, float, Q>;
    PYBIND11_TYPE_CASTER(Vec, const_name("tuple[float, ...]"));

    bool load(handle src, bool convert) {
        if (!src || PyUnicode_Check(src.ptr()) || PyBytes_Check(src.ptr()) ||
            !PySequence_Check(src.ptr()))
            return false;
        sequence seq = reinterpret_borrow<sequence>(src);
        if (seq.size() != size_t(L)) return false;
        for (glm::length_t i = 0; i < L; ++i) {
            make_caster<float> c;
            if (!c.load(seq[size_t(i)], convert)) return false;
            value[i] = cast_op<float>(c);
        }
        return true;
    }

    static handle cast(const Vec &v, return_value_policy, handle) {
        tuple t(L);
        for (glm::length_t i = 0; i < L; ++i)
            PyTuple_SET_ITEM(t.ptr(), i, PyFloat_FromDouble(double(v[i])));
        return t.release();
    }
};

}  // namespace pybind11::detail

namespace microsculpt::python {

// ---- declarations of the per-area binding files -----------------------------------------

void declare_image(py::module_ &m);
void declare_camera(py::module_ &m);
void declare_envmap(py::module_ &m);
void declare_mesh(py::module_ &m);
void declare_material(py::module_ &m);
void declare_light(py::module_ &m);
/// MeshList, MaterialList, LightList, CameraList: after their element classes.
void declare_scene_lists(py::module_ &m);
void declare_scene(py::module_ &m);
void declare_render(py::module_ &m);
void declare_strokes(py::module_ &m);
void declare_bake(py::module_ &m);
/// Pickling of Scene, Environment, Camera, Light: after the classes are declared.
void declare_pickle(py::module_ &m);

// ---- GIL release and warnings -----------------------------------------------------------

/// Installs the library's warning sink (a queue) — called once by module.cpp.
void install_warning_queue(py::module_ &m);
/// Raises the queued warnings as microsculpt.MicrosculptWarning (GIL held). Throws
/// error_already_set when the warnings filter turns one into an error.
void flush_warnings();
/// Drops the queued warnings' exceptions: used while another exception is in flight.
void flush_warnings_noexcept();
/// Drops the queued warnings without raising them.
void discard_warnings();

/// Runs f() without the GIL, then raises the warnings it produced. f must not touch
/// Python objects.
template <typename F>
auto without_gil(F &&f) -> decltype(f()) {
    using R = decltype(f());
    if constexpr (std::is_void_v<R>) {
        try {
            py::gil_scoped_release release;
            f();
        } catch (...) {
            flush_warnings_noexcept();
            throw;
        }
        flush_warnings();
    } else {
        std::unique_ptr<R> result;
        try {
            py::gil_scoped_release release;
            result = std::make_unique<R>(f());
        } catch (...) {
            flush_warnings_noexcept();
            throw;
        }
        flush_warnings();
        return std::move(*result);
    }
}

// ---- argument checks --------------------------------------------------------------------

/// Throws ValueError("<what>: must be finite") for NaN/Inf.
Float check_finite(Float v, const std::string &what);
Vec3f check_finite(const Vec3f &v, const std::string &what);
/// Throws ValueError unless lo <= v <= hi.
Float check_range(Float v, Float lo, Float hi, const std::string &what);
/// A path argument: str or os.PathLike, as a UTF-8 string (TypeError otherwise).
std::string path_string(py::handle obj, const std::string &what);

// ---- numpy arrays -----------------------------------------------------------------------

/// A read-only float32 array of the given shape holding a copy of `data`.
py::array_t<float> float_array(const float *data, const std::vector<py::ssize_t> &shape);
/// The image as a read-only float32 (H, W, C) array.
py::array_t<float> image_to_array(const Image &image);
/// A float32 array of shape (H, W), (H, W, C) with C in 1..4 as an Image. Throws TypeError
/// for another type or dtype, ValueError for another shape or a non-finite value.
Image array_to_image(py::handle obj, const std::string &what);

/// Vertex arrays: std::vector<glm::vec<C>> as a read-only (N, C) float32 array.
template <glm::length_t C>
py::array_t<float> vectors_to_array(const std::vector<glm::vec<C, float, glm::defaultp>> &v) {
    static_assert(sizeof(glm::vec<C, float, glm::defaultp>) == C * sizeof(float));
    return float_array(v.empty() ? nullptr : &v[0][0], {py::ssize_t(v.size()), py::ssize_t(C)});
}
/// A scalar per vertex as a read-only (N,) float32 array.
py::array_t<float> scalars_to_array(const std::vector<Float> &v);

/// Checks that `obj` is a float32 numpy array of shape (n, C) (or (n,) when C == 0) with
/// finite values and returns it as float32 data, row-major. `what` names the argument in
/// messages ("Mesh 'quad/0'.positions").
std::vector<float> checked_array(py::handle obj, size_t n, int channels, const std::string &what);

template <glm::length_t C>
std::vector<glm::vec<C, float, glm::defaultp>> array_to_vectors(py::handle obj, size_t n,
                                                                const std::string &what) {
    std::vector<float> flat = checked_array(obj, n, int(C), what);
    std::vector<glm::vec<C, float, glm::defaultp>> out(n);
    for (size_t i = 0; i < n; ++i)
        for (glm::length_t c = 0; c < C; ++c) out[i][c] = flat[i * C + size_t(c)];
    return out;
}

// ---- handles to scene elements ----------------------------------------------------------

/// Which vector of Scene a SceneItem<T> indexes, and the element's name in messages.
template <typename T>
struct SceneMember;
template <>
struct SceneMember<Mesh> {
    static std::vector<Mesh> &of(Scene &s) { return s.meshes; }
    static constexpr const char *kind = "mesh";
};
template <>
struct SceneMember<Material> {
    static std::vector<Material> &of(Scene &s) { return s.materials; }
    static constexpr const char *kind = "material";
};
template <>
struct SceneMember<Light> {
    static std::vector<Light> &of(Scene &s) { return s.lights; }
    static constexpr const char *kind = "light";
};
template <>
struct SceneMember<Camera> {
    static std::vector<Camera> &of(Scene &s) { return s.cameras; }
    static constexpr const char *kind = "camera";
};

/// A reference to element `index` of a scene's vector, or a value of its own.
template <typename T>
class SceneItem {
  public:
    explicit SceneItem(T value) : m_value(std::make_shared<T>(std::move(value))) {}
    SceneItem(std::shared_ptr<Scene> scene, size_t index)
        : m_scene(std::move(scene)), m_index(index) {}

    /// The element; IndexError when it has been removed from its scene since.
    T &get() const {
        if (!m_scene) return *m_value;
        std::vector<T> &v = SceneMember<T>::of(*m_scene);
        if (m_index >= v.size())
            throw py::index_error(
                std::string(SceneMember<T>::kind) + " " + std::to_string(m_index) +
                " no longer exists in its scene (the scene has " + std::to_string(v.size()) + ")");
        return v[m_index];
    }
    bool in_scene() const { return bool(m_scene); }
    size_t index() const { return m_index; }
    const std::shared_ptr<Scene> &scene() const { return m_scene; }

  private:
    std::shared_ptr<Scene> m_scene;
    size_t m_index = 0;
    std::shared_ptr<T> m_value;
};

/// Normalises a Python index into [0, size) or throws IndexError.
size_t list_index(py::ssize_t i, size_t size, const char *kind);

}  // namespace microsculpt::python
