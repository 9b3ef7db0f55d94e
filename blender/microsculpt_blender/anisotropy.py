"""KHR_materials_anisotropy on a Principled BSDF of Blender 3.4 (Cycles): owns the roughness
mapping (KHR's α along and across the grooves → Blender's roughness and anisotropic) and
the shader nodes that evaluate it per texel.

Conventions (DESIGN §3): glTF α = roughness²; along the stretch direction t (KHR's
anisotropy direction, n × groove) α_t = mix(α, 1, s²); across it α_b = α. Blender's
Principled (Cycles principled v1, the Disney mapping): aspect = √(1 − 0.9·anisotropic),
α_x = R²/aspect along its Tangent input rotated by anisotropic_rotation·2π about n, α_y =
R²·aspect. So t ↦ Blender's rotated tangent, and α_x·α_y = R⁴, α_y/α_x = aspect²: R =
(α_t·α_b)^¼ and anisotropic = (1 − α_b/α_t)/0.9. Blender cannot make α_t/α_b larger than
10 (aspect ≥ √0.1): past that the ratio is clamped to 10 keeping α_t (the highlight's
stretch) exact, α_b = α_t/10 — measured on the Khronos samples, this agrees with
microsculpt's image far better than keeping α_b or the product (docs/blender.md). Every
node the add-on adds is named "microsculpt:*", so re-wiring a material replaces them."""

import math

PREFIX = "microsculpt:"
MAX_RATIO = 10.0  # α_x / α_y at anisotropic = 1 (1 / 0.1)


def blender_parameters(roughness, strength):
    """(Blender roughness R, anisotropic, clamped) that give glTF (roughness, strength)'s α
    along and across the grooves, the scalar twin of the node chain in `wire`."""
    alpha = roughness * roughness
    alpha_t = alpha + (1.0 - alpha) * strength * strength
    q = alpha / max(alpha_t, 1e-8) if alpha_t > 0 else 1.0
    clamped = q < 1.0 / MAX_RATIO
    q = max(q, 1.0 / MAX_RATIO)
    anisotropic = (1.0 - q) / 0.9
    r = min(math.sqrt(alpha_t * math.sqrt(q)), 1.0)
    return r, anisotropic, clamped


class _Graph:
    """Adds named Math nodes to a node tree, laid out in a column left of the BSDF."""

    def __init__(self, tree, x, y):
        self.tree, self.x, self.y, self.count = tree, x, y, 0

    def node(self, kind, label, **props):
        n = self.tree.nodes.new(kind)
        n.name = n.label = PREFIX + label
        n.location = (self.x - 180 * (self.count // 8), self.y - 40 * (self.count % 8))
        self.count += 1
        for k, v in props.items():
            setattr(n, k, v)
        return n

    def math(self, op, a, b=None, c=None, clamp=False, label=None):
        n = self.node("ShaderNodeMath", label or op.lower(), operation=op, use_clamp=clamp)
        for i, v in enumerate((a, b, c)):
            if v is None:
                continue
            if isinstance(v, (int, float)):
                n.inputs[i].default_value = float(v)
            else:
                self.tree.links.new(v, n.inputs[i])
        return n.outputs[0]


def find_principled(material):
    if not material or not material.use_nodes:
        return None
    for n in material.node_tree.nodes:
        if n.bl_idname == "ShaderNodeBsdfPrincipled":
            return n
    return None


def _remove_previous(tree, bsdf):
    """Removes the nodes of an earlier wiring; returns what fed Roughness before it."""
    source = None
    keep = tree.nodes.get(PREFIX + "gltf roughness")
    if keep is not None:
        if keep.inputs[0].is_linked:
            source = keep.inputs[0].links[0].from_socket
        else:
            source = keep.inputs[0].default_value
    for n in [n for n in tree.nodes if n.name.startswith(PREFIX)]:
        tree.nodes.remove(n)
    if source is None:
        rough = bsdf.inputs["Roughness"]
        source = rough.links[0].from_socket if rough.is_linked else rough.default_value
    return source


SIGN_ATTRIBUTE = "microsculpt_bitangent_sign"


def add_bitangent_sign(mesh, uv_map):
    """Stores glTF's bitangent sign w per face corner as the attribute SIGN_ATTRIBUTE and
    returns whether any corner is mirrored (w = −1). glTF's bitangent w·(n × t) points up
    the texture image (toward −v of glTF's UVs, v running down); Blender's importer flips v
    (v' = 1 − v), so it points along +v' and Blender's MikkTSpace sign for the chart is w
    itself (measured: a mirrored sphere's render agrees only so)."""
    import numpy as np

    if uv_map not in mesh.uv_layers:
        return False
    mesh.calc_tangents(uvmap=uv_map)
    signs = np.empty(len(mesh.loops), dtype=np.float32)
    mesh.loops.foreach_get("bitangent_sign", signs)
    mesh.free_tangents()
    w = signs
    attr = mesh.attributes.get(SIGN_ATTRIBUTE) or mesh.attributes.new(
        SIGN_ATTRIBUTE, "FLOAT", "CORNER"
    )
    attr.data.foreach_set("value", w)
    return bool((w < 0).any())


def wire(material, ext, image=None, uv_map="UVMap", tangent_map=None, mirrored=False):
    """Wires `ext` (a KHR_materials_anisotropy dict) into the material's Principled BSDF.
    image: the anisotropy texture as a bpy image (or None); uv_map: the UV map it is read
    with; tangent_map: the UV map of the tangent frame (TEXCOORD_0's); mirrored: a mesh
    using the material has mirrored UV charts, whose meshes carry SIGN_ATTRIBUTE — the KHR
    direction is in (t, w·(n × t)) and Blender rotates from t toward n × t, so the angle is
    multiplied by w. Returns a list of warnings (e.g. where Blender's mapping had to be
    clamped)."""
    bsdf = find_principled(material)
    if bsdf is None:
        return [f"material '{material.name}' has no Principled BSDF: anisotropy not wired"]
    tree = material.node_tree
    warnings = []
    rough_source = _remove_previous(tree, bsdf)
    g = _Graph(tree, bsdf.location.x - 260, bsdf.location.y - 200)
    strength = float(ext.get("anisotropyStrength", 0.0))
    rotation = float(ext.get("anisotropyRotation", 0.0))

    # glTF roughness, as the importer wired it (factor × texture G, or a constant).
    r = g.math("ADD", rough_source, 0.0, label="gltf roughness")
    if image is not None:
        uv = g.node("ShaderNodeUVMap", "anisotropy uv", uv_map=uv_map)
        tex = g.node("ShaderNodeTexImage", "anisotropy texture", image=image)
        tex.interpolation = "Linear"
        image.colorspace_settings.name = "Non-Color"
        tree.links.new(uv.outputs[0], tex.inputs["Vector"])
        sep = g.node("ShaderNodeSeparateColor", "anisotropy rgb")
        tree.links.new(tex.outputs["Color"], sep.inputs[0])
        # The direction is filtered as a vector (the texture's RG), its angle taken after:
        # no 0/2π seam. Blender's rotation input is a fraction of a turn.
        x = g.math("MULTIPLY_ADD", sep.outputs[0], 2.0, -1.0, label="direction x")
        y = g.math("MULTIPLY_ADD", sep.outputs[1], 2.0, -1.0, label="direction y")
        angle = g.math("ARCTAN2", y, x, label="direction angle")
        turns = g.math(
            "MULTIPLY_ADD", angle, 1.0 / (2 * math.pi), rotation / (2 * math.pi), label="rotation"
        )
        s = g.math("MULTIPLY", sep.outputs[2], strength, label="strength")
    else:
        turns = rotation / (2 * math.pi)
        s = strength
    # α, α_t = α + (1 − α)s², q = α_b/α_t clamped to [0.1, 1].
    alpha = g.math("MULTIPLY", r, r, label="alpha")
    s2 = g.math("MULTIPLY", s, s, label="strength^2") if not isinstance(s, float) else s * s
    one_minus = g.math("SUBTRACT", 1.0, alpha, label="1-alpha")
    alpha_t = g.math("MULTIPLY_ADD", one_minus, s2, alpha, label="alpha_t")
    q = g.math("DIVIDE", alpha, g.math("MAXIMUM", alpha_t, 1e-8), label="alpha_b/alpha_t")
    q = g.math("MAXIMUM", q, 1.0 / MAX_RATIO, clamp=True, label="ratio clamped")
    aniso = g.math("MULTIPLY_ADD", q, -1.0 / 0.9, 1.0 / 0.9, clamp=True, label="anisotropic")
    # R² = α_x·aspect = α_t·√q: exact α_t, and α_b too while q ≥ 0.1.
    rough = g.math("SQRT", g.math("MULTIPLY", alpha_t, g.math("SQRT", q)), clamp=True, label="R")
    links = tree.links
    links.new(rough, bsdf.inputs["Roughness"])
    links.new(aniso, bsdf.inputs["Anisotropic"])
    if mirrored:
        sign = g.node("ShaderNodeAttribute", "bitangent sign", attribute_name=SIGN_ATTRIBUTE)
        turns = g.math("MULTIPLY", turns, sign.outputs["Fac"], label="rotation signed")
    if isinstance(turns, float):
        bsdf.inputs["Anisotropic Rotation"].default_value = turns % 1.0
    else:
        links.new(turns, bsdf.inputs["Anisotropic Rotation"])
    tangent = g.node("ShaderNodeTangent", "tangent", direction_type="UV_MAP")
    tangent.uv_map = tangent_map or uv_map
    links.new(tangent.outputs[0], bsdf.inputs["Tangent"])
    # microsculpt's lobe is single-scattering GGX.
    bsdf.distribution = "GGX"
    if image is None and isinstance(rough_source, float):
        _, _, clamped = blender_parameters(rough_source, strength)
        if clamped:
            warnings.append(
                f"material '{material.name}': alpha along/across the grooves exceeds "
                f"Blender's reach ({MAX_RATIO:g}); clamped, the stretch kept"
            )
    return warnings
