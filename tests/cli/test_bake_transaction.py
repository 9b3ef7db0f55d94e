"""`bake --gltf` writes the tangent map and the glTF set (.gltf, .bin, textures) as one
transaction: when any file cannot be written, none is (and files already there stay)."""

import json

from cli_support import run
from test_bake import grid_with_field


def test_bake_gltf_writes_all_or_nothing(exe, tmp_path):
    scene = grid_with_field(tmp_path / "grid.gltf")
    outdir = tmp_path / "out"
    outdir.mkdir()
    # The tangent map's target is a directory: the glTF set must not be written either.
    (outdir / "map.png").mkdir()
    r = run(
        exe, "bake", scene, "--size", 16, "-o", outdir / "map.png", "--gltf", outdir / "scene.gltf"
    )
    assert r.returncode == 1, (r.stdout, r.stderr)
    errors = [
        l
        for l in r.stderr.splitlines()
        if l.startswith("microsculpt:") and not l.startswith("microsculpt: warning:")
    ]
    assert len(errors) == 1 and "map.png" in errors[0], r.stderr
    assert sorted(p.name for p in outdir.iterdir()) == ["map.png"], list(outdir.iterdir())
    assert list((outdir / "map.png").iterdir()) == []

    # A UDIM bake whose second tile's target is a directory: no tile, no glTF.
    (outdir / "map.png").rmdir()
    (outdir / "tiles.1002.png").mkdir()
    udim_scene = grid_with_field(tmp_path / "udim.gltf", udim=True)
    r = run(
        exe,
        "bake",
        udim_scene,
        "--size",
        16,
        "--udim",
        "-o",
        outdir / "tiles.png",
        "--gltf",
        outdir / "scene.gltf",
    )
    assert r.returncode == 1, (r.stdout, r.stderr)
    assert sorted(p.name for p in outdir.iterdir()) == ["tiles.1002.png"], list(outdir.iterdir())

    # Files from an earlier successful bake survive a failed one unchanged.
    (outdir / "tiles.1002.png").rmdir()
    r = run(
        exe, "bake", scene, "--size", 16, "-o", outdir / "map.png", "--gltf", outdir / "scene.gltf"
    )
    assert r.returncode == 0, r.stderr
    before = {p.name: p.read_bytes() for p in outdir.iterdir()}
    assert "scene.gltf" in before and "map.png" in before
    assert json.loads(before["scene.gltf"])["asset"]["version"] == "2.0"
    (outdir / "blocker.png").mkdir()
    r = run(
        exe,
        "bake",
        scene,
        "--size",
        32,
        "-o",
        outdir / "blocker.png",
        "--gltf",
        outdir / "scene.gltf",
    )
    assert r.returncode == 1, (r.stdout, r.stderr)
    after = {p.name: p.read_bytes() for p in outdir.iterdir() if p.is_file()}
    assert after == before
