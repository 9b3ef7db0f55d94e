// scene/scene.h — the scene model shared by the tracer, the brush engine and the baker.
//
// World space is right-handed, +Y up (glTF). Meshes are stored in local space and placed
// by instances (one per glTF node that references a mesh primitive). Lights are the glTF
// punctual lights first, then those added on the command line (DESIGN §5, §8).
// The environment is optional (no environment = black background).
// `source` keeps the parsed glTF document so that export (sculpt, bake) writes the input
// scene back with the edits; it is opaque outside the gltf family (core/gltf/src/gltf_source.h).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "scene/camera.h"
#include "scene/envmap.h"
#include "scene/lights.h"
#include "scene/material.h"
#include "scene/mesh.h"
#include "util/texture.h"

namespace microsculpt {

struct GltfSource;  // defined in core/gltf/src/gltf_source.h

struct Scene {
    std::string path;  ///< the file it was loaded from ("" for generated scenes)
    std::vector<Mesh> meshes;
    std::vector<Instance> instances;
    std::vector<Material> materials;
    std::vector<Texture> textures;
    std::vector<Light> lights;
    std::vector<Camera> cameras;
    std::shared_ptr<const EnvironmentMap> environment;
    std::shared_ptr<const GltfSource> source;
    /// Every file the scene was read from, as opened: the glTF/GLB, its external buffers and
    /// images, and an environment map loaded for it (cli's load_scene). Commands refuse to
    /// write an output over any of them (util/overwrite_guard.h). Empty for a scene made in
    /// memory (generated, unpickled, or loaded from bytes).
    std::vector<std::string> files;

    /// World-space bounds of all instances.
    Bounds3f bounds() const;
    /// The material of a mesh (default_material() when mesh.material < 0).
    const Material &material_of(const Mesh &mesh) const;
    /// Index of the camera with that name, or −1.
    int find_camera(const std::string &name) const;
};

/// The glTF default material: white base colour, metallic 1, roughness 1 (glTF spec).
const Material &default_material();

}  // namespace microsculpt
