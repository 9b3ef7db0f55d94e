"""Peer benchmark (issues 9 and 22): Monte Carlo efficiency 1/(relMSE * s) of microsculpt,
Mitsuba 3 (llvm_ad_rgb) at each of its samplers and, with --cycles, Blender's Cycles at its
default sampling pattern, on two scenes every tool reads equally, measured in the same run.

Scenes (written by this script into OUT/):
  sphere   an anisotropic GGX metal UV sphere (glTF metallic 1, roughness 0.35,
           KHR_materials_anisotropy strength 0.8 along the UV tangent) under the studio
           environment map; Mitsuba: roughconductor, GGX, alpha_u = mix(r², 1, s²) along
           dp/du and alpha_v = r² (the KHR mapping), specular_reflectance = base colour
           (Mitsuba has no Schlick F0 conductor, so images differ slightly: each tool is
           compared with its own reference). Cycles: the glTF imported by the add-on
           (bpy.ops.microsculpt.import_gltf), the settings in scripts/bench_peers_cycles.py.
  softbox  the same sphere under a small one-sided emissive square (no environment).
The mesh is the same vertex arrays in glTF (microsculpt, Cycles) and PLY (Mitsuba). Each
tool renders a high-spp reference (--ref-passes passes of 128 spp with other seeds;
Mitsuba's with its independent sampler, one reference for all its samplers) and a 64-spp
image per setting; relMSE = mean((v − r)² / (r² + 1e-2)) over pixels and channels, less
the reference's own share (its passes' variance of the mean, see reference()), both
printed. Mitsuba's orthogonal sampler needs a prime-square sample count: it runs at the
prime square nearest to --spp (49 for 64), shown in the spp column. Seconds are tracing
time — microsculpt: the `--stats` tracing time, without the BVH build; Mitsuba: mi.render
of a kernel already compiled by a warm-up call of the same size; Cycles: the path-tracing
wall time of its own render-scheduler report (no start-up, sync, BVH build) — median and
range over --repeats timed runs, the tools interleaved in each round. All run on --threads
threads. The table gives each setting's efficiency and microsculpt's ratio to it (at the
medians, the range from the timing extremes, and at each one's fastest run), then the best
setting per peer and overall against the 1.5× target, and each peer reference's mean
against microsculpt's (more than 3% apart is flagged: different units or mapping, so its
figures compare a different image). Not part of CI.
"""

import argparse
import json
import math
import os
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


MITSUBA_SAMPLERS = ["independent", "stratified", "multijitter", "orthogonal", "ldsampler"]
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


def reference(passes):
    """(mean image, its own share of a relMSE against it) of independent passes. The
    measured relMSE of an image v against a reference r of finite spp is E(v − r)² =
    Var v + Var r over (r² + 1e-2): the share of Var r — the passes' sample variance over
    their count, per pixel — is subtracted from every tool's figure, so that a low-variance
    sampler is not charged for the noise of the reference it is compared with."""
    stack = np.stack(passes)
    mean = stack.mean(0)
    var_of_mean = stack.var(0, ddof=1) / len(passes)
    return mean, float(np.mean(var_of_mean / (mean**2 + 1e-2)))


def microsculpt_render(exe, gltf, env, res, spp, seed, threads, out, mi, sampler=None):
    """(image, tracing seconds) of one microsculpt render; `sampler` is its --sampler
    (its default when None)."""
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
    if sampler:
        cmd += ["--sampler", sampler]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit("microsculpt failed: " + r.stderr)
    secs = float(re.search(r"\+ ([0-9.]+) s tracing", r.stdout + r.stderr).group(1))
    img = np.array(mi.Bitmap(str(out)), dtype=np.float64)[..., :3]
    return img, secs


def mitsuba_scene(mi, ply, env, softbox, res, sampler, spp):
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
            "sampler": {"type": sampler, "sample_count": spp},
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


def is_prime(n):
    return n > 1 and all(n % k for k in range(2, int(n**0.5) + 1))


def sampler_spp(sampler, spp):
    """The sample count a Mitsuba sampler runs at for a requested spp: the orthogonal
    sampler (Owen's orthogonal-array sampling) needs the square of a prime and would
    otherwise round up by itself, so it gets the prime square nearest to spp (the smaller
    on a tie); every other sampler runs at spp."""
    if sampler != "orthogonal":
        return spp
    squares = [p * p for p in range(2, 4 * int(spp**0.5) + 3) if is_prime(p)]
    return min(squares, key=lambda q: (abs(q - spp), q))


def blender_env(home):
    """Blender's environment as tests/blender/conftest.py gives it: HOME holding the add-on
    and its preferences, no PYTHONPATH, the system's directories first on PATH."""
    env = dict(os.environ, HOME=str(home))
    for k in ("PYTHONPATH", "XDG_CONFIG_HOME", "PYENV_VERSION"):
        env.pop(k, None)
    env["PATH"] = "/usr/bin:/bin:" + env.get("PATH", "")
    return env


def cycles_render(a, gltf, env, jobs, tag, mi):
    """Renders jobs ([(spp, seed)]) of one scene in one Blender process; returns
    [(image, path-tracing seconds)] and the sampling pattern. The seconds are the 'Path
    Tracing' wall time of Cycles' render-scheduler report (one per render): no Blender
    start-up, scene sync or device update (BVH build, shader compile, light tables)."""
    out = pathlib.Path(a.out)
    settings = {
        "gltf": str(pathlib.Path(gltf).resolve()),
        "env": str(pathlib.Path(env).resolve()) if env else None,
        "res": a.res,
        "threads": a.threads,
        "bounces": 7,
        "eye": EYE,
        "fov": FOV,
        "jobs": [
            {"spp": spp, "seed": seed, "out": str((out / f"cy_{tag}_{i}.exr").resolve())}
            for i, (spp, seed) in enumerate(jobs)
        ],
    }
    path = out / f"cy_{tag}.json"
    path.write_text(json.dumps(settings))
    script = pathlib.Path(__file__).resolve().parent / "bench_peers_cycles.py"
    cmd = [a.cycles, "-b", "--debug-cycles", "--verbose", "2", "--python-exit-code", "1"]
    r = subprocess.run(
        cmd + ["--python", str(script), "--", str(path)],
        capture_output=True,
        text=True,
        env=blender_env(a.blender_home),
    )
    text = r.stdout + r.stderr
    mark = "MICROSCULPT_CYCLES "
    done = [json.loads(l[len(mark) :]) for l in r.stdout.splitlines() if l.startswith(mark)]
    times = [float(t) for t in re.findall(r"^\s*Path Tracing\s+([0-9.]+)", text, re.M)]
    if r.returncode != 0 or len(done) != len(jobs) or len(times) != len(jobs):
        raise SystemExit(f"{path}: Cycles failed (exit {r.returncode}):\n" + text[-3000:])
    imgs = [np.array(mi.Bitmap(j["out"]), dtype=np.float64)[..., :3] for j in done]
    return list(zip(imgs, times)), done[0]["pattern"]


def spread(xs):
    return f"{np.median(xs):.3f} [{min(xs):.3f}-{max(xs):.3f}]"


def report(name, rows):
    """rows: dicts tool, sampler, spp, mse, secs (list). The table and the best peer (by
    efficiency at the median time)."""
    for r in rows:
        r["mse"] = r["raw"] - r["share"]
        r["eff_raw"] = 1 / (r["raw"] * float(np.median(r["secs"])))
        r["eff"] = 1 / (r["mse"] * float(np.median(r["secs"])))
        r["eff_lo"] = 1 / (r["mse"] * max(r["secs"]))
        r["eff_hi"] = 1 / (r["mse"] * min(r["secs"]))
    ms = rows[0]
    print(f"{name}:")
    print(
        f"  {'tool':<12}{'sampler':<26}{'spp':>4}  {'raw relMSE':>10} {'ref share':>9} "
        f"{'relMSE':>9}  {'seconds median [range]':<24}"
        f"{'1/(relMSE*s)':>13}  microsculpt/peer: medians [range], fastest runs"
    )
    for r in rows:
        ratio = f"{ms['eff'] / r['eff']:.2f} [{ms['eff_lo'] / r['eff_hi']:.2f}-"
        ratio += f"{ms['eff_hi'] / r['eff_lo']:.2f}], {ms['eff_hi'] / r['eff_hi']:.2f}"
        print(
            f"  {r['tool']:<12}{r['sampler']:<26}{r['spp']:>4}  {r['raw']:10.3e} "
            f"{r['share']:9.2e} {r['mse']:9.3e}  "
            f"{spread(r['secs']):<24}{r['eff']:13.1f}  {'-' if r is ms else ratio}"
        )
    peers = rows[1:]
    for tool in sorted({r["tool"] for r in peers}):
        best = max((r for r in peers if r["tool"] == tool), key=lambda r: r["eff"])
        print(f"  best {tool}: {best['sampler']}, microsculpt/it {ms['eff'] / best['eff']:.2f}")
    if peers:
        best = max(peers, key=lambda r: r["eff"])
        ratio, fastest = ms["eff"] / best["eff"], ms["eff_hi"] / best["eff_hi"]
        print(
            f"  best peer: {best['tool']} {best['sampler']}; microsculpt/it {ratio:.2f} at the "
            f"medians, {fastest:.2f} at the fastest runs "
            f"(target 1.5: {'met' if min(ratio, fastest) >= 1.5 else 'NOT met'}); with the "
            f"raw relMSE {ms['eff_raw'] / best['eff_raw']:.2f}"
        )


def mean_check(label, mean, ms_mean):
    ratio = mean / ms_mean
    note = "" if abs(ratio - 1) <= 0.03 else "  CAVEAT: more than 3% apart"
    print(f"  {label} reference mean / microsculpt's: {ratio:.4f}{note}")


def write_scenes(out, rings):
    """Writes the two scenes into OUT: sphere.ply (Mitsuba's mesh), sphere.gltf and
    softbox.gltf (microsculpt's and Cycles'). Returns (ply path, triangle count)."""
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    pos, nrm, uv, tris = uv_sphere(rings)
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
    return ply, len(tris)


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
    ap.add_argument("--repeats", type=int, default=3, help="timed runs of each setting")
    ap.add_argument(
        "--peer-samplers",
        default=",".join(MITSUBA_SAMPLERS),
        help="comma-separated Mitsuba samplers (default: all)",
    )
    ap.add_argument("--mitsuba-sampler", help="one Mitsuba sampler: --peer-samplers with one")
    ap.add_argument("--cycles", help="Blender executable: add Cycles as a peer")
    ap.add_argument("--blender-home", help="HOME with the microsculpt add-on enabled")
    a = ap.parse_args()
    samplers = [s for s in (a.mitsuba_sampler or a.peer_samplers).split(",") if s]
    unknown = sorted(set(samplers) - set(MITSUBA_SAMPLERS))
    if unknown:
        ap.error(f"--peer-samplers: unknown {', '.join(unknown)} (known: {MITSUBA_SAMPLERS})")
    if a.cycles and not a.blender_home:
        ap.error("--cycles needs --blender-home")

    import drjit as dr
    import mitsuba as mi

    mi.set_variant("llvm_ad_rgb")
    dr.set_thread_count(a.threads)

    out = pathlib.Path(a.out)
    ply, n_tris = write_scenes(out, a.rings)
    print(
        f"peer benchmark: {n_tris}-triangle anisotropic GGX sphere, {a.res}x{a.res}, "
        f"{a.spp} spp vs {a.ref_passes}x128-spp references, {a.threads} threads, "
        f"{a.repeats} timed runs of each setting interleaved; Mitsuba {mi.__version__} "
        f"llvm_ad_rgb ({', '.join(samplers)})" + (f"; Cycles ({a.cycles})" if a.cycles else "")
    )
    for tag, name, gltf, env, softbox in [
        ("sphere", "sphere under the studio map", out / "sphere.gltf", a.env, False),
        ("softbox", "sphere under a small softbox", out / "softbox.gltf", None, True),
    ]:
        # References, each tool its own: passes of 128 spp with other seeds. Mitsuba's use
        # independent samples whatever is tested: passes of a stratified sampler with other
        # seeds can correlate with the tested image and flatter its error. Cycles' use its
        # default pattern (it has no independent one), seeded apart.
        ms_ref = out / "ms_ref.exr"
        ref, share = reference(
            [
                microsculpt_render(
                    a.microsculpt, gltf, env, a.res, 128, 1000 + p, a.threads, ms_ref, mi
                )[0]
                for p in range(a.ref_passes)
            ]
        )
        ref_scene = mitsuba_scene(mi, ply, env, softbox, a.res, "independent", 128)
        mref, mshare = reference(
            [mitsuba_render(mi, dr, ref_scene, 128, 1000 + p)[0] for p in range(a.ref_passes)]
        )
        del ref_scene
        rows = [{"tool": "microsculpt", "sampler": "sobol (its own)", "spp": a.spp, "secs": []}]
        scenes = {}
        for s in samplers:
            n = sampler_spp(s, a.spp)
            scenes[s] = mitsuba_scene(mi, ply, env, softbox, a.res, s, n)
            got = scenes[s].sensors()[0].sampler().sample_count()
            if got != n:
                raise SystemExit(f"mitsuba {s}: asked for {n} spp, it runs {got}")
            rows.append({"tool": "mitsuba", "sampler": s, "spp": n, "secs": []})
        if a.cycles:
            runs, pattern = cycles_render(
                a, gltf, env, [(128, 1000 + p) for p in range(a.ref_passes)], tag + "_ref", mi
            )
            cref, cshare = reference([img for img, _ in runs])
            rows.append({"tool": "cycles", "sampler": pattern.lower(), "spp": a.spp, "secs": []})
        # Timed runs, interleaved: microsculpt, each Mitsuba sampler, Cycles, again. The
        # images of a setting are the same in every round (fixed seeds).
        for rnd in range(a.repeats):
            img, secs = microsculpt_render(
                a.microsculpt, gltf, env, a.res, a.spp, 0, a.threads, out / "ms.exr", mi
            )
            rows[0]["secs"].append(secs)
            rows[0]["raw"], rows[0]["share"] = rel_mse(img, ref), share
            for row in rows[1:]:
                if row["tool"] == "mitsuba":
                    scene = scenes[row["sampler"]]
                    if rnd == 0:  # warm-up: compiles the kernel
                        mitsuba_render(mi, dr, scene, row["spp"], 0)
                    img_m, secs = mitsuba_render(mi, dr, scene, row["spp"], 0)
                    row["raw"], row["share"] = rel_mse(img_m, mref), mshare
                else:
                    [(img_c, secs)], _ = cycles_render(a, gltf, env, [(a.spp, 0)], tag, mi)
                    row["raw"], row["share"] = rel_mse(img_c, cref), cshare
                row["secs"].append(secs)
        report(name, rows)
        mean_check("mitsuba", mref.mean(), ref.mean())
        if a.cycles:
            mean_check("cycles", cref.mean(), ref.mean())
        print(f"  microsculpt reference mean {ref.mean():.4f}")


if __name__ == "__main__":
    main()
