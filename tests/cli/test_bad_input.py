"""The bad-input corpus (tests/bad_input/make_corpus.py) through the executable: every case
exits with its code (1 = bad input, 2 = usage), prints exactly one error line that names
the file or option and carries a fragment of the message of the check meant to refuse it,
leaves its output folder empty (no output, no temporary) and every input file byte for byte
as it was, and stays within a memory budget (RLIMIT_AS in the child) and a time budget."""

import hashlib
import os
import pathlib
import re
import resource
import subprocess
import sys

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "bad_input"))
import make_corpus  # noqa: E402

# Address space for one case: TBB and Embree reserve a few hundred MiB of virtual memory
# for threads and allocators; a case that tried to allocate what its input declares
# (gigabytes) fails with bad_alloc, whose message names no file, so the case fails.
MEMORY_LIMIT = 3 << 30
TIME_LIMIT = 60 if not os.environ.get("MICROSCULPT_SANITIZED") else 300  # seconds

CASES = make_corpus.make_cases()


# Under AddressSanitizer (scripts/sanitize.sh) the shadow memory needs terabytes of
# address space: the limit is dropped there (ASan reports bad allocations itself).
SANITIZED = os.environ.get("MICROSCULPT_SANITIZED") == "1"


def limit_memory():
    if not SANITIZED:
        resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))


@pytest.fixture(scope="module")
def corpus(tmp_path_factory):
    root = tmp_path_factory.mktemp("bad_input")
    make_corpus.write_corpus(root)
    return root


def test_corpus_is_large_enough():
    assert len(CASES) >= 160, len(CASES)
    assert sum(1 for c in CASES if not c["known_gap"]) >= 160
    assert len({c["name"] for c in CASES}) == len(CASES)


# A file name (scene.gltf, a.1001.png, bindir) or an option (--res): what a needle must
# hold more of than these to name a check.
NAME_TOKEN = re.compile(r"--[\w-]+|[\w.-]+\.(?:gltf|glb|bin|png|jpg|exr|hdr|pfm|json|txt|obj)\b")


@pytest.mark.parametrize("case", CASES, ids=[c["name"] for c in CASES])
def test_needles_name_a_check(case):
    """Every needle is a fragment of a check's message, not just the name of the file or
    option the case is about: without the file and option names it keeps words."""
    needle, names = case["needle"], case["names"]
    assert names and needle and needle != names, case["name"]
    rest = NAME_TOKEN.sub("", needle.replace(names, ""))
    for name in case["files"]:
        rest = rest.replace(name, "")
    words = re.findall(r"[A-Za-z]{2,}", rest)
    assert len(words) >= 2 and sum(map(len, words)) >= 8, (case["name"], needle, rest)


def snapshot(folder):
    """Every file and folder under `folder`: relative path -> sha256 of its bytes (or
    'folder')."""
    return {
        str(p.relative_to(folder)): "folder"
        if p.is_dir()
        else hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
    }


PARAMS = [
    pytest.param(
        c,
        id=c["name"],
        marks=[pytest.mark.xfail(strict=True, reason=c["known_gap"])] if c["known_gap"] else [],
    )
    for c in CASES
]


@pytest.mark.parametrize("case", PARAMS)
def test_bad_input_case(exe, corpus, case):
    d = corpus / case["name"]
    args = [a.replace("{in}", str(d / "in")).replace("{out}", str(d / "out")) for a in case["args"]]
    inputs_before = snapshot(d / "in")
    r = subprocess.run(
        [str(pathlib.Path(exe).resolve()), *args],
        capture_output=True,
        text=True,
        timeout=TIME_LIMIT,
        preexec_fn=limit_memory,
        cwd=d,
    )
    # The inputs byte for byte first: not one written over, added or removed.
    assert snapshot(d / "in") == inputs_before, r.stderr[-2000:]
    assert r.returncode == case["exit"], (r.returncode, r.stdout, r.stderr[-2000:])
    lines = [l for l in r.stderr.splitlines() if l.strip()]
    if case["exit"] == 1:
        errors = [
            l
            for l in lines
            if l.startswith("microsculpt:") and not l.startswith("microsculpt: warning:")
        ]
        # Exactly one error line, nothing else but microsculpt's own warnings.
        assert len(errors) == 1, r.stderr
        assert all(l.startswith("microsculpt:") for l in lines), r.stderr
    else:
        errors = [l for l in lines if case["needle"] in l]
        assert errors, r.stderr
    assert case["needle"] in errors[0], (case["needle"], errors[0])
    assert case["names"] in errors[0], (case["names"], errors[0])
    assert len(errors[0]) < 1000, errors[0]
    assert list((d / "out").iterdir()) == [], list((d / "out").iterdir())
