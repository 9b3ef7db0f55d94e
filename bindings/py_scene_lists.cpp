// bindings/py_scene_lists.cpp — MeshList, MaterialList, LightList and CameraList: the list
// views of a scene's vectors (py_item_list.h), indexable by position or name; lights and
// cameras can be appended, inserted, replaced and removed.
#include <algorithm>

#include "py_item_list.h"

namespace microsculpt::python {

namespace {

template <typename T>
void declare_list(py::module_ &m, const char *name, bool mutable_list) {
    using List = ItemList<T>;
    const char *kind = SceneMember<T>::kind;
    py::class_<List> cls(m, name);
    cls.def("__len__", [](const List &l) { return l.items().size(); });
    cls.def(
        "__getitem__",
        [kind](const List &l, py::ssize_t i) {
            return SceneItem<T>(l.scene, list_index(i, l.items().size(), kind));
        },
        py::arg("index"));
    cls.def(
        "__getitem__",
        [kind](const List &l, const std::string &key) {
            const std::vector<T> &v = l.items();
            std::string names;
            for (size_t i = 0; i < v.size(); ++i) {
                if (item_name(v[i]) == key) return SceneItem<T>(l.scene, i);
                names += (names.empty() ? "'" : ", '") + item_name(v[i]) + "'";
            }
            throw py::key_error(std::string("no ") + kind + " named '" + key + "' (" +
                                (names.empty() ? std::string("none") : names) + ")");
        },
        py::arg("name"));
    cls.def("__iter__", [](const List &l) {
        py::list out;
        for (size_t i = 0; i < l.items().size(); ++i) out.append(SceneItem<T>(l.scene, i));
        return py::iter(out);
    });
    cls.def("names", [](const List &l) {
        std::vector<std::string> out;
        for (const T &item : l.items()) out.push_back(item_name(item));
        return out;
    });
    cls.def("__repr__", [name](const List &l) {
        std::string s = std::string(name) + "([";
        for (size_t i = 0; i < l.items().size(); ++i)
            s += (i ? ", '" : "'") + item_name(l.items()[i]) + "'";
        return s + "])";
    });
    if (!mutable_list) return;
    cls.def(
        "append", [](const List &l, const SceneItem<T> &item) { l.items().push_back(item.get()); },
        py::arg("item"), "Appends a copy of item.");
    cls.def(
        "insert",
        [](const List &l, py::ssize_t i, const SceneItem<T> &item) {
            T value = item.get();
            py::ssize_t n = py::ssize_t(l.items().size());
            if (i < 0) i = std::max<py::ssize_t>(0, i + n);
            l.items().insert(l.items().begin() + std::min(i, n), std::move(value));
        },
        py::arg("index"), py::arg("item"));
    cls.def(
        "extend",
        [](const List &l, py::iterable items) {
            std::vector<T> values;
            for (py::handle h : items) values.push_back(h.cast<const SceneItem<T> &>().get());
            l.items().insert(l.items().end(), values.begin(), values.end());
        },
        py::arg("items"));
    cls.def(
        "__setitem__",
        [kind](const List &l, py::ssize_t i, const SceneItem<T> &item) {
            T value = item.get();
            l.items()[list_index(i, l.items().size(), kind)] = std::move(value);
        },
        py::arg("index"), py::arg("item"));
    cls.def(
        "__delitem__",
        [kind](const List &l, py::ssize_t i) {
            l.items().erase(l.items().begin() + py::ssize_t(list_index(i, l.items().size(), kind)));
        },
        py::arg("index"));
    cls.def("clear", [](const List &l) { l.items().clear(); });
}

}  // namespace

void declare_scene_lists(py::module_ &m) {
    declare_list<Mesh>(m, "MeshList", false);
    declare_list<Material>(m, "MaterialList", false);
    declare_list<Light>(m, "LightList", true);
    declare_list<Camera>(m, "CameraList", true);
}

}  // namespace microsculpt::python
