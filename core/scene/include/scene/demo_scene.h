// scene/demo_scene.h — the built-in demo scene (DESIGN §1 scenes/, `microsculpt demo`).
//
// The scene: an anisotropic brushed-metal sphere, a brushed disc (concentric grooves) and a
// torus with UVs standing on a grey dielectric floor, a perspective camera, and one point
// light (KHR_lights_punctual), all in one glTF (.gltf + .bin, KHR_materials_anisotropy
// on the metals). It is lit by a procedural studio environment of coloured softboxes
// written as an OpenEXR lat-long map (DESIGN §2 mapping). Everything is generated here;
// nothing is copied from elsewhere.
#pragma once

#include <string>

#include "util/image.h"

namespace microsculpt {

struct DemoScenePaths {
    std::string gltf;         ///< <dir>/demo.gltf (its buffer is <dir>/demo.bin)
    std::string environment;  ///< <dir>/studio.exr
};

/// Writes the demo scene into `dir` (created if missing); files are written atomically.
DemoScenePaths write_demo_scene(const std::string &dir);

/// The procedural studio environment, width × width/2 texels, linear RGB: a dark
/// gradient room with a large warm key softbox, a cool rim strip, a magenta-ish fill and a
/// ceiling panel, all with soft edges (no texel exceeds ~50, none is NaN).
Image make_studio_environment(int width = 512);

}  // namespace microsculpt
