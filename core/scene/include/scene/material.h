// scene/material.h — the glTF metallic-roughness material (+ KHR_materials_anisotropy,
// KHR_materials_emissive_strength).
//
// Factors multiply texture values exactly as in glTF 2.0: baseColor = factor ×
// texture(sRGB-decoded); metallic = factor × texture.B, roughness = factor × texture.G;
// emission = emissive_factor × emissive_texture × emissive_strength.
// Anisotropy (KHR_materials_anisotropy): the texture's RG (× 2 − 1) is a direction in
// tangent space (T, B), rotated by anisotropy_rotation (radians, CCW from T); B channel
// multiplies anisotropy_strength. That direction is the STRETCH direction t; the groove
// direction stored in microsculpt's field is u = t × n (DESIGN §3; see field/line_field.h).
#pragma once

#include <string>

#include "util/math.h"
#include "util/texture.h"

namespace microsculpt {

struct Material {
    std::string name;
    Vec4f base_color_factor{1.f};
    TextureRef base_color_texture;
    Float metallic_factor = 1.f;
    Float roughness_factor = 1.f;
    TextureRef metallic_roughness_texture;
    TextureRef normal_texture;
    Float normal_scale = 1.f;
    Color3f emissive_factor{0.f};
    TextureRef emissive_texture;
    Float emissive_strength = 1.f;

    bool has_anisotropy = false;  ///< the material carries KHR_materials_anisotropy
    Float anisotropy_strength = 0.f;
    Float anisotropy_rotation = 0.f;  ///< radians
    TextureRef anisotropy_texture;

    /// KHR_materials_specular specularFactor: weight of the dielectric specular layer
    /// (0 turns a dielectric into pure Lambert). Metals ignore it.
    Float specular_factor = 1.f;

    bool double_sided = false;
};

}  // namespace microsculpt
