// bindings/py_item_list.h — scene.meshes / materials / lights / cameras as Python list views
// (py_scene_lists.cpp binds them; py_scene.cpp assigns whole lists): a live view of one of
// the scene's vectors whose items are SceneItem handles (py_common.h), so an item never
// points into a vector that has since changed.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "py_common.h"

namespace microsculpt::python {

/// scene.meshes / materials / lights / cameras: a live view of the scene's vector whose
/// items are SceneItem handles. Lights and cameras can be appended, replaced and removed.
template <typename T>
struct ItemList {
    std::shared_ptr<Scene> scene;
    std::vector<T> &items() const { return SceneMember<T>::of(*scene); }
};

template <typename T>
std::string item_name(const T &item) {
    return item.name;
}

/// Replaces a scene's vector from a Python iterable of items (all checked first).
template <typename T>
void assign_list(Scene &scene, py::iterable items) {
    std::vector<T> values;
    for (py::handle h : items) values.push_back(h.cast<const SceneItem<T> &>().get());
    SceneMember<T>::of(scene) = std::move(values);
}

}  // namespace microsculpt::python
