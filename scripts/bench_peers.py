"""Peer benchmark (issue 9): Monte Carlo efficiency 1/(relMSE * s) of microsculpt and
Mitsuba 3 (llvm_ad_rgb) on two scenes both tools read equally, measured in the same run.

Scenes (written by this script into OUT/):
  sphere   an anisotropic GGX metal UV sphere (glTF metallic 1, roughness 0.35,
           KHR_materials_anisotropy strength 0.8 along the UV tangent) under the studio
           environment map; Mitsuba: roughconductor, GGX, alpha_u = mix(r², 1, s²) along
           dp/du and alpha_v = r² (the KHR mapping), specular_reflectance = base colour
           (Mitsuba has no Schlick F0 conductor, so images differ slightly: each tool is
           compared with its own reference).
  softbox  the same sphere under a small one-sided emissive square (no environment).
The mesh is the same vertex arrays in glTF (microsculpt) and PLY (Mitsuba). Each tool
renders a high-spp reference (several passes with other seeds; Mitsuba's with its
independent sampler whatever --mitsuba-sampler says) and a 64-spp image;
relMSE = mean((v − r)² / (r² + 1e-2)) over pixels and channels; seconds are tracing time
(microsculpt: the `--stats` tracing time, without the BVH build; Mitsuba: mi.render of a
kernel already compiled by a warm-up call of the same size). Both run on --threads
threads. Not part of CI.
"""

import argparse
import json
import math
import pathlib
import re
import subprocess
import time

import numpy as np


def uv_sphere(rings):
    segs = 2 * rings
    i, j = np.meshgrid(np.arange(rings + 1), np.arange(segs + 1), indexing="ij")
    theta = math.pi * i / rings
    phi = 2 * math.pi * j / segs
    n = np.stack([np.sin(theta) * np.cos(phi), np.cos(theta), -np.sin(theta) * np.sin(phi)], -1)
    uv = np.stack([j / segs, i / rings], -1)
    idx = i * (segs + 1) + j
    a, b = idx[:-1, :-1], idx[1:, :-1]
    c, d = idx[:-1, 1:], idx[1:, 1:]
    tris = np.concatenate(
        [np.stack([a, b, c], -1).reshape(-1, 3), np.stack([c, b, d], -1).reshape(-1, 3)]
    )
    pos = n.reshape(-1, 3).astype(np.float32)
    p0, p1, p2 = pos[tris[:, 0]], pos[tris[:, 1]], pos[tris[:, 2]]
    area = np.linalg.norm(np.cross(p1 - p0, p2 - p0), axis=1)
    tris = tris[area > 1e-12]
    return (
        pos,
        n.reshape(-1, 3).astype(np.float32),
        uv.reshape(-1, 2).astype(np.float32),
        tris.astype(np.uint32),
    )


def write_ply(path, pos, nrm, uv, tris):
    with open(path, "wb") as f:
        f.write(
            (
                "ply\nformat binary_little_endian 1.0\nelement vertex %d\n"
                "property float x\nproperty float y\nproperty float z\n"
                "property float nx\nproperty float ny\nproperty float nz\n"
                "property float u\nproperty float v\nelement face %d\n"
                "property list uchar int vertex_indices\nend_header\n" % (len(pos), len(tris))
            ).encode()
        )
        f.write(np.concatenate([pos, nrm, uv], 1).astype("<f4").tobytes())
        faces = np.zeros(len(tris), dtype=[("n", "u1"), ("i", "<i4", 3)])
        faces["n"] = 3
        faces["i"] = tris
        f.write(faces.tobytes())


def write_gltf(path, meshes):
    """meshes: list of (name, pos, nrm, uv or None, tris, material dict)."""
    blob = bytearray()
    views, accessors, gl_meshes, materials, nodes = [], [], [], [], []

    def add(arr, typ, ctype, target, minmax=False):
        while len(blob) % 4:
            blob.append(0)
        off = len(blob)
        blob.extend(arr.tobytes())
        views.append(
            {"buffer": 0, "byteOffset": off, "byteLength": len(blob) - off, "target": target}
        )
        acc = {
            "bufferView": len(views) - 1,
            "componentType": ctype,
            "count": int(arr.shape[0]),
            "type": typ,
        }
        if minmax:
            acc["min"] = arr.min(0).tolist()
            acc["max"] = arr.max(0).tolist()
        accessors.append(acc)
        return len(accessors) - 1

    for name, pos, nrm, uv, tris, mat in meshes:
        attrs = {
            "POSITION": add(pos.astype("<f4"), "VEC3", 5126, 34962, True),
            "NORMAL": add(nrm.astype("<f4"), "VEC3", 5126, 34962),
        }
        if uv is not None:
            attrs["TEXCOORD_0"] = add(uv.astype("<f4"), "VEC2", 5126, 34962)
        ind = add(tris.reshape(-1).astype("<u4"), "SCALAR", 5125, 34963)
        materials.append(mat)
        gl_meshes.append(
            {
                "name": name,
                "primitives": [
                    {"attributes": attrs, "indices": ind, "material": len(materials) - 1}
                ],
            }
        )
        nodes.append({"mesh": len(gl_meshes) - 1})
    path = pathlib.Path(path)
    bin_path = path.with_suffix(".bin")
    bin_path.write_bytes(bytes(blob))
    doc = {
        "asset": {"version": "2.0", "generator": "microsculpt bench_peers"},
        "extensionsUsed": ["KHR_materials_anisotropy", "KHR_materials_emissive_strength"],
        "scene": 0,
        "scenes": [{"nodes": list(range(len(nodes)))}],
        "nodes": nodes,
        "meshes": gl_meshes,
        "materials": materials,
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"uri": bin_path.name, "byteLength": len(blob)}],
    }
    path.write_text(json.dumps(doc))


BASE = [0.95, 0.93, 0.88]
ROUGHNESS, STRENGTH = 0.35, 0.8
EYE, FOV = [0.0, 0.6, 3.2], 40.0
BOX_HALF, BOX_CENTRE, BOX_RADIANCE = 0.3, [0.8, 2.2, 1.2], 30.0


def quad():
    a = BOX_HALF
    cx, cy, cz = BOX_CENTRE
    pos = np.array(
        [[cx - a, cy, cz - a], [cx + a, cy, cz - a], [cx + a, cy, cz + a], [cx - a, cy, cz + a]],
        np.float32,
    )  # counter-clockwise seen from below
    nrm = np.tile(np.array([[0, -1, 0]], np.float32), (4, 1))
    return pos, nrm, np.array([[0, 1, 2], [0, 2, 3]], np.uint32)


def rel_mse(img, ref):
    return float(np.mean((img - ref) ** 2 / (ref**2 + 1e-2)))


def microsculpt_render(exe, gltf, env, res, spp, seed, threads, out, mi):
    cmd = [
        exe,
        "render",
        str(gltf),
        "--res",
        f"{res}x{res}",
        "--spp",
        str(spp),
        "--seed",
        str(seed),
        "--threads",
        str(threads),
        "--lookat",
        ",".join(map(str, EYE)) + ":0,0,0",
        "--fov",
        str(FOV),
        "--stats",
        "-o",
        str(out),
    ]
    if env:
        cmd += ["--env", env]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit("microsculpt failed: " + r.stderr)
    secs = float(re.search(r"\+ ([0-9.]+) s tracing", r.stdout + r.stderr).group(1))
    img = np.array(mi.Bitmap(str(out)), dtype=np.float64)[..., :3]
    return img, secs


def mitsuba_scene(mi, ply, env, softbox, res, spp_sampler):
    alpha = ROUGHNESS**2
    alpha_u = alpha + (1 - alpha) * STRENGTH**2
    T = mi.ScalarTransform4f
    d = {
        "type": "scene",
        "integrator": {"type": "path", "max_depth": 9},
        "sensor": {
            "type": "perspective",
            "fov": FOV,
            "fov_axis": "y",
            "to_world": T().look_at(origin=EYE, target=[0, 0, 0], up=[0, 1, 0]),
            "sampler": {"type": spp_sampler, "sample_count": 64},
            "film": {
                "type": "hdrfilm",
                "width": res,
                "height": res,
                "rfilter": {"type": "box"},
                "pixel_format": "rgb",
            },
        },
        "sphere": {
            "type": "ply",
            "filename": str(ply),
            "bsdf": {
                "type": "roughconductor",
                "distribution": "ggx",
                "alpha_u": alpha_u,
                "alpha_v": alpha,
                "material": "none",
                "specular_reflectance": {"type": "rgb", "value": BASE},
            },
        },
    }
    if env:
        d["env"] = {"type": "envmap", "filename": env}
    if softbox:
        d["box"] = {
            "type": "rectangle",
            "to_world": T().translate(BOX_CENTRE)
            @ T().rotate([1, 0, 0], 90)
            @ T().scale([BOX_HALF, BOX_HALF, 1]),
            "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": 0}},
            "emitter": {"type": "area", "radiance": {"type": "rgb", "value": BOX_RADIANCE}},
        }
    return mi.load_dict(d)


def mitsuba_render(mi, dr, scene, spp, seed):
    t0 = time.perf_counter()
    img = mi.render(scene, spp=spp, seed=seed)
    dr.eval(img)
    dr.sync_thread()
    arr = np.array(img, dtype=np.float64)[..., :3]
    return arr, time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--microsculpt", required=True)
    ap.add_argument("--env", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--res", type=int, default=128)
    ap.add_argument("--spp", type=int, default=64)
    ap.add_argument("--ref-passes", type=int, default=8, help="reference = passes x 128 spp")
    ap.add_argument("--rings", type=int, default=250)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--mitsuba-sampler", default="independent")
    a = ap.parse_args()

    import drjit as dr
    import mitsuba as mi

    mi.set_variant("llvm_ad_rgb")
    dr.set_thread_count(a.threads)

    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    pos, nrm, uv, tris = uv_sphere(a.rings)
    ply = out / "sphere.ply"
    write_ply(ply, pos, nrm, uv, tris)
    metal = {
        "pbrMetallicRoughness": {
            "baseColorFactor": BASE + [1],
            "metallicFactor": 1,
            "roughnessFactor": ROUGHNESS,
        },
        "extensions": {"KHR_materials_anisotropy": {"anisotropyStrength": STRENGTH}},
    }
    glow = {
        "pbrMetallicRoughness": {"baseColorFactor": [0, 0, 0, 1], "metallicFactor": 0},
        "emissiveFactor": [1, 1, 1],
        "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": BOX_RADIANCE}},
    }
    qp, qn, qt = quad()
    write_gltf(out / "sphere.gltf", [("sphere", pos, nrm, uv, tris, metal)])
    write_gltf(
        out / "softbox.gltf",
        [("sphere", pos, nrm, uv, tris, metal), ("softbox", qp, qn, None, qt, glow)],
    )
    print(
        f"peer benchmark: {len(tris)}-triangle anisotropic GGX sphere, {a.res}x{a.res}, "
        f"{a.spp} spp vs {a.ref_passes}x128-spp references, {a.threads} threads; "
        f"Mitsuba {mi.__version__} llvm_ad_rgb ({a.mitsuba_sampler} sampler)"
    )
    ratios = []
    for name, gltf, env, softbox in [
        ("sphere under the studio map", out / "sphere.gltf", a.env, False),
        ("sphere under a small softbox", out / "softbox.gltf", None, True),
    ]:
        # microsculpt
        ref = np.zeros((a.res, a.res, 3))
        for p in range(a.ref_passes):
            img, _ = microsculpt_render(
                a.microsculpt, gltf, env, a.res, 128, 1000 + p, a.threads, out / "ms_ref.exr", mi
            )
            ref += img / a.ref_passes
        img, ms_s = microsculpt_render(
            a.microsculpt, gltf, env, a.res, a.spp, 0, a.threads, out / "ms.exr", mi
        )
        ms_mse = rel_mse(img, ref)
        # Mitsuba
        # The reference always uses independent samples: passes of a stratified sampler
        # with other seeds can correlate with the tested image and flatter its error.
        ref_scene = mitsuba_scene(mi, ply, env, softbox, a.res, "independent")
        scene = mitsuba_scene(mi, ply, env, softbox, a.res, a.mitsuba_sampler)
        mref = np.zeros((a.res, a.res, 3))
        for p in range(a.ref_passes):
            img_m, _ = mitsuba_render(mi, dr, ref_scene, 128, 1000 + p)
            mref += img_m / a.ref_passes
        mitsuba_render(mi, dr, scene, a.spp, 0)  # warm-up: compiles the kernel
        img_m, mi_s = mitsuba_render(mi, dr, scene, a.spp, 0)
        mi_mse = rel_mse(img_m, mref)
        e_ms, e_mi = 1 / (ms_mse * ms_s), 1 / (mi_mse * mi_s)
        ratios.append(e_ms / e_mi)
        print(f"{name}:")
        print(
            f"  microsculpt  relMSE {ms_mse:.3e}, {ms_s:.3f} s, 1/(relMSE*s) = {e_ms:.1f}"
            f"  (mean {ref.mean():.4f})"
        )
        print(
            f"  mitsuba      relMSE {mi_mse:.3e}, {mi_s:.3f} s, 1/(relMSE*s) = {e_mi:.1f}"
            f"  (mean {mref.mean():.4f})"
        )
        print(f"  efficiency ratio microsculpt / mitsuba: {e_ms / e_mi:.2f}")


if __name__ == "__main__":
    main()
