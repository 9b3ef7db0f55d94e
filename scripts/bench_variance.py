"""Variance benchmark (issue 22, not part of CI): how much each tool's estimator gains from
its stratified sampler, without a reference image, on the scenes of bench_peers.py.

bench_peers.py compares relMSE against high-spp references, which carry noise of their
own (it subtracts an estimate of it). This script needs none: it renders --seeds images
per setting at --spp with seeds 0, 1, ... and estimates the per-pixel variance of one
image from the pairs (2k, 2k + 1) as (a − b)² / 2, relative to the setting's own mean
image m: var = mean((a − b)² / (m² + 1e-2)) / 2 over pixels and channels, the same
normalisation as bench_peers' relMSE (relMSE = variance + bias²; every setting here is
unbiased, so its relMSE at that spp is this variance). Printed per setting: the variance
with its standard error over the pairs, the stratification gain (the independent
sampler's variance over the setting's, per tool), and, for microsculpt against the peer
setting with the lowest variance, the ratio of their variances in B × B blocks of the
image (where on the image one tool is noisier: --blocks).

    build/peers-venv/bin/python scripts/bench_variance.py --microsculpt build/cli/microsculpt \\
        --env ../shared/data/env/studio_small_03_1k.hdr [--scene sphere|softbox] [--seeds 16]

build/peers-venv is the venv with Mitsuba that scripts/bench_peers.sh sets up (run it once).
Microsculpt runs with `--max-depth 8`, Mitsuba's path integrator with max_depth 9 (the
same paths: Mitsuba counts the camera vertex). Timing is left to bench_peers.py.
"""

import argparse
import os
import pathlib
import re
import subprocess
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import bench_peers as bp  # noqa: E402


def paired_variance(images, mean=None):
    """(mean variance, its standard error, per-pixel variance map) of one image of the
    setting, from consecutive pairs of independent renders, relative to `mean` (the
    renders' own mean image by default)."""
    stack = np.stack(images)
    m = stack.mean(0) if mean is None else mean
    norm = m**2 + 1e-2
    pairs = [(stack[2 * k] - stack[2 * k + 1]) ** 2 / (2 * norm) for k in range(len(images) // 2)]
    per_pair = np.array([p.mean() for p in pairs])
    sem = per_pair.std(ddof=1) / np.sqrt(len(per_pair))
    return per_pair.mean(), sem, np.mean(pairs, 0).mean(-1)


def microsculpt_images(a, gltf, env, sampler, mi):
    out = pathlib.Path(a.out) / "variance.exr"
    return [
        bp.microsculpt_render(
            a.microsculpt, gltf, env, a.res, a.spp, seed, a.threads, out, mi, sampler
        )[0]
        for seed in range(a.seeds)
    ]


_REGISTERED = set()


def register_split_integrator(mi, dr):
    """Registers `msplit`: Mitsuba direct lighting with the emitter sample and the BSDF
    sample combined by the power heuristic, drawn in the order its path integrator draws
    them at the first vertex (so with jittered rays its image has the path integrator's
    variance); `mode` 1 keeps only the light-sampled term, 2 only the BSDF-sampled one
    (both still MIS-weighted), 0 both; `centre` traces every camera ray through its
    pixel's centre (the film sample is still drawn, so the other dimensions stay
    aligned). For the sphere under an environment: the BSDF sample of a convex sphere
    always escapes, so direct lighting is the whole image. Written on the Python
    ADIntegrator base, whose ray generation is Python and can be replaced."""
    if "msplit" in _REGISTERED:
        return
    _REGISTERED.add("msplit")
    from mitsuba.python.ad.integrators.common import ADIntegrator

    def power(a, b):
        w = a * a / (a * a + b * b)
        return dr.select(dr.isfinite(w), w, 0)

    class Split(ADIntegrator):
        def __init__(self, props):
            super().__init__(props)
            self.mode = props.get("mode", 0)
            self.centre = props.get("centre", False)

        def sample_rays(self, scene, sensor, sampler):
            ray, weight, pos = super().sample_rays(scene, sensor, sampler)
            if not self.centre:
                return ray, weight, pos
            # With the box filter `pos` is the pixel's integer corner.
            uv = (mi.Vector2f(pos) + 0.5) * dr.rcp(mi.ScalarVector2f(sensor.film().crop_size()))
            ray, weight = sensor.sample_ray_differential(
                time=sensor.shutter_open(), sample1=0, sample2=uv, sample3=mi.Vector2f(0.0)
            )
            return ray, weight, pos

        def sample(self, mode, scene, sampler, ray, active, **kwargs):
            ray = mi.Ray3f(ray)
            si = scene.ray_intersect(ray, active)
            valid = si.is_valid()
            result = dr.select(valid, mi.Color3f(0), si.emitter(scene).eval(si, ~valid))
            bsdf, ctx = si.bsdf(mi.RayDifferential3f(ray)), mi.BSDFContext()
            ds, em_weight = scene.sample_emitter_direction(si, sampler.next_2d(valid), True, valid)
            f, f_pdf = bsdf.eval_pdf(ctx, si, si.to_local(ds.d), valid)
            light = em_weight * f * power(ds.pdf, f_pdf)
            bs, bs_weight = bsdf.sample(
                ctx, si, sampler.next_1d(valid), sampler.next_2d(valid), valid
            )
            si2 = scene.ray_intersect(si.spawn_ray(si.to_world(bs.wo)), valid)
            escaped = valid & ~si2.is_valid()
            em_pdf = scene.pdf_emitter_direction(si, mi.DirectionSample3f(scene, si2, si), escaped)
            L = si2.emitter(scene).eval(si2, escaped)
            bsdf_term = dr.select(escaped, bs_weight * L * power(bs.pdf, em_pdf), 0)
            if self.mode != 2:
                result += dr.select(valid, light, 0)
            if self.mode != 1:
                result += bsdf_term
            return mi.Spectrum(result), mi.Bool(True), [], None

    mi.register_integrator("msplit", lambda props: Split(props))


def split_scene(mi, ply, env, res, sampler, spp, mode, centre=False):
    scene = bp.mitsuba_scene(mi, ply, env, False, res, sampler, spp)
    params = {"type": "scene", "integrator": {"type": "msplit", "mode": mode, "centre": centre}}
    for name, obj in [("sensor", scene.sensors()[0]), ("sphere", scene.shapes()[0])]:
        params[name] = obj
    params["env"] = scene.environment()
    return mi.load_dict(params)


def ldconfig():
    r = subprocess.run(["ldconfig", "-p"], capture_output=True, text=True)
    return r.stdout


def block_ratio(ours, theirs, blocks):
    n = ours.shape[0] // blocks

    def agg(x):
        return x[: n * blocks, : n * blocks].reshape(blocks, n, blocks, n).sum((1, 3))

    a, b = agg(ours), agg(theirs)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(b > 1e-9 * b.sum(), a / b, np.nan)
    return ratio, 100 * a / a.sum()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--microsculpt", required=True)
    ap.add_argument("--env", required=True, help="the environment of the sphere scene")
    ap.add_argument("--out", default="build/variance")
    ap.add_argument("--scene", choices=["sphere", "softbox"], default="sphere")
    ap.add_argument("--res", type=int, default=128)
    ap.add_argument("--spp", type=int, default=64)
    ap.add_argument("--seeds", type=int, default=16, help="renders per setting (even)")
    ap.add_argument("--rings", type=int, default=250)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--blocks", type=int, default=8, help="B: the ratio map has B x B blocks")
    ap.add_argument("--peer-samplers", default="independent,multijitter,ldsampler")
    ap.add_argument(
        "--mitsuba-terms",
        action="store_true",
        help="sphere scene: also Mitsuba's light- and BSDF-sampled MIS terms alone",
    )
    ap.add_argument(
        "--mitsuba-pixel-centres",
        action="store_true",
        help="sphere scene: also Mitsuba with every camera ray through its pixel's centre",
    )
    a = ap.parse_args()
    if a.seeds < 4 or a.seeds % 2:
        ap.error("--seeds must be even and at least 4")
    samplers = [s for s in a.peer_samplers.split(",") if s]
    unknown = sorted(set(samplers) - set(bp.MITSUBA_SAMPLERS))
    if unknown:
        ap.error(f"--peer-samplers: unknown {', '.join(unknown)}")

    if not os.environ.get("DRJIT_LIBLLVM_PATH"):
        # Dr.Jit finds Debian's libLLVM-19 only when told where it is (as bench_peers.sh does).
        found = re.search(r"libLLVM(?:-19|\.so\.19)\S* .*=> (\S+)", ldconfig())
        if found:
            os.environ["DRJIT_LIBLLVM_PATH"] = found.group(1)
    import drjit as dr
    import mitsuba as mi

    mi.set_variant("llvm_ad_rgb")
    dr.set_thread_count(a.threads)
    out = pathlib.Path(a.out)
    ply, n_tris = bp.write_scenes(out, a.rings)
    softbox = a.scene == "softbox"
    env = None if softbox else a.env
    gltf = out / f"{a.scene}.gltf"
    print(
        f"variance benchmark: {a.scene}, {n_tris}-triangle sphere, {a.res}x{a.res}, {a.spp} spp, "
        f"{a.seeds} renders per setting ({a.seeds // 2} pairs); Mitsuba {mi.__version__}"
    )
    rows = []
    for sampler in ["sobol", "independent"]:
        v, sem, vmap = paired_variance(microsculpt_images(a, gltf, env, sampler, mi))
        rows.append(("microsculpt", sampler, a.spp, v, sem, vmap))
    for sampler in samplers:
        spp = bp.sampler_spp(sampler, a.spp)
        scene = bp.mitsuba_scene(mi, ply, env, softbox, a.res, sampler, spp)
        images = [bp.mitsuba_render(mi, dr, scene, spp, seed)[0] for seed in range(a.seeds)]
        v, sem, vmap = paired_variance(images)
        rows.append(("mitsuba", sampler, spp, v, sem, vmap))
        del scene
    if a.mitsuba_terms and not softbox:
        register_split_integrator(mi, dr)
        for sampler in samplers:
            spp = bp.sampler_spp(sampler, a.spp)
            images = {}
            for mode in (0, 1, 2):
                scene = split_scene(mi, ply, env, a.res, sampler, spp, mode)
                images[mode] = [
                    bp.mitsuba_render(mi, dr, scene, spp, seed)[0] for seed in range(a.seeds)
                ]
                del scene
            # Each term is normalised by the full image's mean, so the terms add up.
            full_mean = np.stack(images[0]).mean(0)
            for mode, label in [(1, "light term"), (2, "BSDF term")]:
                v, sem, _ = paired_variance(images[mode], full_mean)
                rows.append(("mitsuba " + label, sampler, spp, v, sem, None))
    if a.mitsuba_pixel_centres and not softbox:
        register_split_integrator(mi, dr)
        for sampler in samplers:
            spp = bp.sampler_spp(sampler, a.spp)
            scene = split_scene(mi, ply, env, a.res, sampler, spp, 0, centre=True)
            images = [bp.mitsuba_render(mi, dr, scene, spp, seed)[0] for seed in range(a.seeds)]
            del scene
            v, sem, _ = paired_variance(images)
            rows.append(("mitsuba pixel centres", sampler, spp, v, sem, None))
    indep = {tool: v for tool, s, _, v, _, _ in rows if s == "independent"}
    print(f"  {'tool':22s} {'sampler':12s} {'spp':>4s}  {'variance':>10s} {'± s.e.':>8s}  gain")
    for tool, sampler, spp, v, sem, _ in rows:
        gain = indep[tool] / v if tool in indep else float("nan")
        print(f"  {tool:22s} {sampler:12s} {spp:4d}  {v:10.4e} {sem:8.1e}  {gain:5.2f}x")
    ours = next(r for r in rows if r[0] == "microsculpt" and r[1] == "sobol")
    peers = [r for r in rows if r[0] == "mitsuba" and r[1] != "independent"]
    if peers:
        best = min(peers, key=lambda r: r[3])
        print(
            f"  microsculpt sobol / mitsuba {best[1]}: {ours[3] / best[3]:.3f} "
            "(variance ratio; below 1 means microsculpt is less noisy)"
        )
        ratio, share = block_ratio(ours[5], best[5], a.blocks)
        with np.printoptions(precision=2, suppress=True, linewidth=160, nanstr="  -"):
            print(f"  the same ratio in {a.blocks} x {a.blocks} blocks (top row first):")
            print("  " + str(ratio).replace("\n", "\n  "))
            print("  microsculpt's variance per block, % of its total:")
            print("  " + str(share).replace("\n", "\n  "))


if __name__ == "__main__":
    main()
