"""ms.PreparedScene: a scene's BVH built once and reused by render() — the same images bit
for bit as rendering the Scene, a snapshot that later edits of the Scene do not reach, clear
errors for what it is not."""

import json
import pickle

import numpy as np
import pytest


@pytest.fixture(scope="module")
def scene(ms, demo_dir):
    s = ms.Scene.load(demo_dir["gltf"])
    s.environment = ms.Environment(demo_dir["environment"])
    return s


def test_renders_equal_those_of_the_scene(ms, scene):
    prepared = ms.PreparedScene(scene)
    assert prepared.build_seconds > 0
    for opts in (
        dict(width=48, height=32, spp=4, seed=5),
        dict(width=48, height=32, spp=2, aovs="all", crop=(8, 4, 40, 30)),
        dict(width=40, height=40, spp=2, camera="front", env_strategy="light"),
    ):
        ref = ms.render(scene, **opts)
        for _ in range(2):  # the second render reuses the same build
            got = ms.render(prepared, **opts)
            if isinstance(ref, dict):
                assert list(got) == list(ref)
                for name in ref:
                    assert np.array_equal(got[name], ref[name]), name
            else:
                assert got.dtype == np.float32 and np.array_equal(got, ref)
    assert ms.render(prepared, width=16, height=16, spp=2).max() > 0


def test_is_a_snapshot_of_the_scene(ms, scene):
    s = scene.copy()
    prepared = ms.PreparedScene(s)
    opts = dict(width=32, height=24, spp=2)
    before = ms.render(s, **opts)
    # Sculpt the copy: the Scene's render changes, the prepared one does not.
    x, y, _ = s.cameras["front"].project((-1.25, 0.5, 0.0), 32, 24)
    doc = {
        "microsculpt_strokes": 1,
        "views": [
            {
                "name": "front",
                "camera": "front",
                "width": 32,
                "height": 24,
                "strokes": [
                    {
                        "tool": "highlight",
                        "light": 0,
                        "radius": 8,
                        "points": [[x - 6, y], [x + 6, y + 2]],
                    }
                ],
            }
        ],
    }
    ms.apply_strokes(s, json.loads(json.dumps(doc)))
    assert not np.array_equal(ms.render(s, **opts), before)
    assert np.array_equal(ms.render(prepared, **opts), before)


def test_build_count_counts_builds(ms, scene):
    """The build statistic: one per PreparedScene (and per render of a Scene, which
    prepares it for the call), none per render of a PreparedScene."""
    before = ms.PreparedScene.build_count()
    prepared = ms.PreparedScene(scene)
    assert ms.PreparedScene.build_count() == before + 1
    for _ in range(3):
        ms.render(prepared, width=8, height=8, spp=1)
    assert ms.PreparedScene.build_count() == before + 1
    ms.render(scene, width=8, height=8, spp=1)
    assert ms.PreparedScene.build_count() == before + 2


def test_bad_arguments(ms, scene):
    with pytest.raises(TypeError, match="render: scene must be a Scene or a PreparedScene"):
        ms.render("scene.gltf", width=8, height=8)
    with pytest.raises(ValueError, match="threads"):
        ms.PreparedScene(scene, threads=-1)
    with pytest.raises(TypeError):
        pickle.dumps(ms.PreparedScene(scene))
