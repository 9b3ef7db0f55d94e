// gltf/scene_state.h — a Scene as one self-contained string of bytes, and back, bit for bit:
// what a pickled microsculpt.Scene carries to a Dask worker (DESIGN §9; the Python side,
// bindings/py_pickle.cpp, only wraps these bytes).
//
// The bytes hold three things, so that the scene made from them renders, bakes, sculpts
// and saves exactly like the original, on a machine that shares no file with it:
//  1. the glTF document: what save_gltf writes for the scene as a .glb (buffers and images
//     embedded), made and read back in memory (export_glb, load_gltf_from_memory), so the
//     new scene has a source document and its textures; vertex-edited meshes are baked at
//     16² only (the field travels in 2; a later save bakes again at its own size);
//  2. the in-memory state a save/load round trip does not give back exactly, restored over
//     the loaded scene: every mesh's vertex data and field (texture fields are float in
//     memory but 16-bit PNGs in the file; vertex fields are projected on load) — the field
//     as scene/field_state.h captures it (directions, strengths, every tile's texels, the
//     edited flag) plus what the erase tool and the exporter need besides (the field as
//     loaded, every tile's UDIM number and source texels, the field's sampler and
//     mapping) —, the instances, ALL lights and cameras (those added in memory are not in
//     the source document the exporter copies), the materials' factors and the path;
//  3. the environment: its float texels with rotation (radians, as stored), intensity and
//     MIS-compensation flag — the map itself, never a path.
// Not carried: texture references reassigned in memory and images changed in memory (the
// export does not write them either).
// Layout: "MSSC", format version (kSceneStateVersion), then length-prefixed records in
// the machine's byte order (little-endian everywhere microsculpt runs), ending with the
// field hash (scene/field_state.h) of the scene, which the reader checks.
// Reading trusts nothing: every count is checked against the bytes that remain before
// anything is allocated, sizes and indices against the loaded document, every float for
// being finite (as the glTF loader requires: a state with a NaN would not load again after
// serialize_scene), so damaged,
// truncated or hostile bytes give one microsculpt::Error ("scene state: ...") and never a
// crash or an unbounded allocation. Warnings of the internal load go to the warning sink
// (the Python bindings drop them: they repeat the ones of the original load).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "scene/scene.h"

namespace microsculpt {

/// The version written by serialize_scene; deserialize_scene reads only this one.
constexpr uint32_t kSceneStateVersion = 1;

/// The bytes of `scene` (see above). Errors of the internal export throw
/// microsculpt::Error.
std::string serialize_scene(const Scene &scene);
/// The scene of bytes made by serialize_scene.
Scene deserialize_scene(const std::string &bytes);

/// An environment map alone: size, channels, float texels, rotation, intensity, MIS flag.
std::string serialize_environment(const EnvironmentMap &env);
std::shared_ptr<EnvironmentMap> deserialize_environment(const std::string &bytes);
/// A camera alone (name, eye, target, up, yfov).
std::string serialize_camera(const Camera &camera);
Camera deserialize_camera(const std::string &bytes);
/// A punctual light alone (type, name, position, direction, intensity, cone cosines).
std::string serialize_light(const Light &light);
Light deserialize_light(const std::string &bytes);

}  // namespace microsculpt
