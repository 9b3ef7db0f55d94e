#!/usr/bin/env python3
"""The layout rules of DESIGN §1 and issue 19, checked on the source tree (ctest: layout).

    python3 tests/layout/check_layout.py [ROOT]

Each rule prints one line, PASS or FAIL with what breaks it; the exit status is 1 when one
fails. The rules:
  files      no product source file (core, tracer, cli, bindings, bench, fuzz, blender) has
             more than 800 lines;
  families   core/ holds at least four family libraries (core/<family>/CMakeLists.txt) and at
             most two source files at its top;
  layering   a file of family F includes headers of F and of the families below it only
             (util <- field <- scene <- render <- edit <- gltf), core includes no tracer,
             cli or bindings header, and nothing outside a family reaches its src/;
  embree     exactly one file includes an Embree header: tracer/src/embree_scene.cpp;
  faces      cli/ and bindings/ together include at most two distinct tracer headers, and
             never each other's files;
  cycles     no two modules include each other, directly or through others (a module is a
             header with the source of the same name, and its private x_impl.h; cycles of
             length >= 2 are reported).
"""

import pathlib
import re
import sys

ROOT = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else __file__).resolve()
if ROOT.is_file():
    ROOT = ROOT.parents[2]
FAMILIES = ["util", "field", "scene", "render", "edit", "gltf"]
PRODUCT = ["core", "tracer", "cli", "bindings", "bench", "fuzz", "blender"]
MAX_LINES = 800
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^">]+)[">]', re.M)

failures = []


def report(rule, problems, ok_text):
    if problems:
        failures.append(rule)
        print(f"FAIL {rule}: " + "; ".join(problems[:20]) + (" ..." if len(problems) > 20 else ""))
    else:
        print(f"PASS {rule}: {ok_text}")


def sources(*tops, exts=(".cpp", ".h", ".py", ".pyi", ".html", ".js")):
    for top in tops:
        d = ROOT / top
        if d.is_dir():
            for p in sorted(d.rglob("*")):
                if p.is_file() and p.suffix in exts and "node_modules" not in p.parts:
                    yield p


def includes(path):
    return [(m.group(1), m.group(2)) for m in INCLUDE.finditer(path.read_text(errors="replace"))]


def family_of(path):
    rel = path.relative_to(ROOT).parts
    if rel[0] == "core" and len(rel) > 2 and rel[1] in FAMILIES:
        return rel[1]
    return None


# files
long = []
for p in sources(*PRODUCT):
    n = sum(1 for _ in p.open(errors="replace"))
    if n > MAX_LINES:
        long.append(f"{p.relative_to(ROOT)} has {n} lines")
report("files", long, f"every product source file has at most {MAX_LINES} lines")

# families
fams = [f for f in FAMILIES if (ROOT / "core" / f / "CMakeLists.txt").is_file()]
top = [p.name for p in (ROOT / "core").iterdir() if p.is_file() and p.suffix in (".cpp", ".h")]
problems = []
if len(fams) < 4:
    problems.append(f"only {len(fams)} family libraries ({', '.join(fams)})")
if len(top) > 2:
    problems.append(f"{len(top)} sources at core/'s top ({', '.join(sorted(top))})")
report("families", problems, f"{len(fams)} family libraries, {len(top)} sources at core/'s top")

# layering
rank = {f: i for i, f in enumerate(FAMILIES)}
problems = []
for p in sources("core", "tracer", "cli", "bindings", "bench", "fuzz", "tests"):
    if p.suffix not in (".cpp", ".h"):
        continue
    fam = family_of(p)
    rel = p.relative_to(ROOT)
    for kind, inc in includes(p):
        if kind != '"':
            continue
        if "/src/" in inc or inc.startswith("../") or "/../" in inc:
            problems.append(f"{rel} includes {inc} (a private path)")
            continue
        head = inc.split("/")[0]
        if fam is not None:
            if head in rank and rank[head] > rank[fam]:
                problems.append(f"{rel} ({fam}) includes {inc} ({head} is above it)")
            if head in ("tracer", "cli", "bindings", "bench"):
                problems.append(f"{rel} (core) includes {inc}")
n_core = sum(1 for _ in sources("core"))
report("layering", problems, f"{n_core} core files include only their own and lower families")

# embree
problems, users = [], []
for p in sources(*PRODUCT, "tests"):
    if p.suffix in (".cpp", ".h") and any(re.match(r"embree\d/", inc) for _, inc in includes(p)):
        users.append(str(p.relative_to(ROOT)))
if users != ["tracer/src/embree_scene.cpp"]:
    problems.append("files including Embree: " + (", ".join(users) or "none"))
report("embree", problems, "only tracer/src/embree_scene.cpp includes Embree")

# faces
tracer_headers, problems = set(), []
for face, other in (("cli", "bindings"), ("bindings", "cli")):
    for p in sources(face):
        if p.suffix not in (".cpp", ".h"):
            continue
        for _kind, inc in includes(p):
            if inc.startswith("tracer/"):
                tracer_headers.add(inc)
            if inc.startswith(other + "/"):
                problems.append(f"{p.relative_to(ROOT)} includes {inc}")
if len(tracer_headers) > 2:
    problems.append(f"{len(tracer_headers)} tracer headers: {', '.join(sorted(tracer_headers))}")
report("faces", problems, "cli/ and bindings/ include " + (", ".join(sorted(tracer_headers))))


# cycles: module graph over core and tracer (header + same-named source)
def module_key(path):
    """core/<family>/{include/<family>,src}/x.* -> core/<family>/x; tracer/... -> tracer/x."""
    rel = path.relative_to(ROOT).parts
    lib = rel[:2] if rel[0] == "core" else rel[:1]
    stem = path.stem[: -len("_impl")] if path.stem.endswith("_impl") else path.stem
    return "/".join(lib) + "/" + stem


by_include = {}  # include spelling -> module
files = [p for p in sources("core", "tracer") if p.suffix in (".cpp", ".h")]
for p in files:
    rel = p.relative_to(ROOT).parts
    if "include" in rel:
        by_include["/".join(rel[rel.index("include") + 1 :])] = module_key(p)
graph = {}
for p in files:
    m = module_key(p)
    graph.setdefault(m, set())
    for kind, inc in includes(p):
        if kind != '"':
            continue
        target = by_include.get(inc)
        if target is None and "/" not in inc:  # a private header beside the file
            target = module_key(p.parent / inc) if (p.parent / inc).exists() else None
        if target and target != m:
            graph[m].add(target)
cycles, state = [], {}


def visit(m, stack):
    state[m] = 1
    stack.append(m)
    for n in sorted(graph.get(m, ())):
        if state.get(n) == 1:
            cycles.append(" -> ".join(stack[stack.index(n) :] + [n]))
        elif n not in state:
            visit(n, stack)
    stack.pop()
    state[m] = 2


for m in sorted(graph):
    if m not in state:
        visit(m, [])
report("cycles", cycles, f"{len(graph)} modules, no include cycle")

sys.exit(1 if failures else 0)
