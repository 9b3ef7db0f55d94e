"""The type stubs (bindings/microsculpt/__init__.pyi) against the module they describe.

Every function and method the stub declares must exist in the module with the same
parameter names in the same order and the same defaults (the native signatures take their
defaults from the C++ option structs, so the stub cannot drift from C++ either), and a
docstring the stub carries must be the module's own text. The native side is read from
pybind11's signature lines (parsed with `ast`, not with the stub's parser); pure-Python
functions through `inspect`.
"""

import ast
import inspect
import pathlib
import re

import pytest

STUB = "__init__.pyi"


def _stub_tree(ms):
    return ast.parse((pathlib.Path(ms.__file__).parent / STUB).read_text())


def _literal(node):
    """The value of a default in the stub or in a native signature; lists and tuples
    compare equal (pybind11 prints a std::array default as a tuple or a list)."""
    value = ast.literal_eval(node)
    return tuple(value) if isinstance(value, list) else value


def _params(args, skip_self):
    """[(name, default or Ellipsis when none / not a literal)] of an ast.arguments."""
    positional = args.posonlyargs + args.args
    defaults = [None] * (len(positional) - len(args.defaults)) + list(args.defaults)
    out = []
    for a, d in zip(positional, defaults):
        out.append((a.arg, _default(d)))
    for a, d in zip(args.kwonlyargs, args.kw_defaults):
        out.append((a.arg, _default(d)))
    if skip_self and out and out[0][0] in ("self", "cls"):
        out = out[1:]
    return out


def _default(node):
    if node is None:
        return "<required>"
    try:
        return _literal(node)
    except ValueError:
        return Ellipsis  # not a literal (e.g. an object): names are still compared


def _native_signatures(obj, name):
    """The parameter lists of a pybind11 function's signature lines (one per overload),
    or None when `obj` is not a pybind11 function."""
    doc = getattr(obj, "__doc__", None) or ""
    if type(obj).__name__ not in ("builtin_function_or_method", "instancemethod"):
        return None
    lines = doc.splitlines()
    sigs = [ln for ln in lines if re.match(rf"^(\d+\. )?{re.escape(name)}\(", ln)]
    if lines and lines[0].startswith(name + "(*args, **kwargs)"):
        sigs = sigs[1:]
    out = []
    for line in sigs:
        text = re.sub(r"^\d+\. ", "", line)
        text = re.sub(r"<[^<>]*>", "...", text)  # object reprs as defaults
        tree = ast.parse("def " + text + ": ...")
        out.append(_params(tree.body[0].args, skip_self=True))
    return out


def _native_doc(obj, name):
    """The docstring text after pybind11's signature line (single overload only)."""
    doc = obj.__doc__ or ""
    lines = doc.splitlines()
    if lines and lines[0].startswith(name + "("):
        lines = lines[1:]
    return "\n".join(lines).strip()


def _declared(ms):
    """(qualified name, module object, [stub FunctionDefs]) for every function and method
    the stub declares (overloads grouped), properties left out."""
    tree = _stub_tree(ms)
    groups = {}

    def add(qual, owner, fn):
        decorators = {getattr(d, "id", getattr(d, "attr", None)) for d in fn.decorator_list}
        if decorators & {"property", "setter"}:
            return
        groups.setdefault(qual, (owner, fn.name, []))[2].append(fn)

    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            add(node.name, ms, node)
        elif isinstance(node, ast.ClassDef):
            cls = getattr(ms, node.name)
            for sub in node.body:
                if isinstance(sub, ast.FunctionDef):
                    add(node.name + "." + sub.name, cls, sub)
    return groups


def test_every_stubbed_callable_exists_with_its_names_and_defaults(ms):
    groups = _declared(ms)
    checked = 0
    problems = []
    for qual, (owner, name, fns) in groups.items():
        assert hasattr(owner, name), f"{qual} is in the stub but not in the module"
        obj = getattr(owner, name)
        static = any(getattr(d, "id", None) == "staticmethod" for d in fns[0].decorator_list)
        stubbed = sorted(
            (_params(f.args, skip_self=owner is not ms and not static) for f in fns), key=repr
        )
        native = _native_signatures(obj, name)
        if native is None:  # a pure-Python function or a Python-level class
            sig = inspect.signature(obj)
            native = [
                [
                    (
                        p.name,
                        "<required>" if p.default is inspect.Parameter.empty else p.default,
                    )
                    for p in sig.parameters.values()
                    if p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)
                ]
            ]
            if native[0] and native[0][0][0] in ("self", "cls"):
                native[0] = native[0][1:]
            native = [[(n, tuple(d) if isinstance(d, list) else d) for n, d in native[0]]]
        native = sorted(native, key=repr)
        checked += 1
        if len(stubbed) != len(native):
            problems.append(f"{qual}: {len(stubbed)} overloads in the stub, {len(native)} native")
            continue
        for s, n in zip(stubbed, native):
            if [p for p, _ in s] != [p for p, _ in n]:
                problems.append(f"{qual}: parameters {[p for p, _ in s]} vs {[p for p, _ in n]}")
                continue
            for (p, ds), (_, dn) in zip(s, n):
                if ds is not Ellipsis and dn is not Ellipsis and ds != dn:
                    problems.append(f"{qual}({p}): stub default {ds!r}, module {dn!r}")
    assert not problems, "\n".join(problems)
    # The walk really read the stub: its main entry points are among the checked ones.
    assert checked >= 60, checked
    for qual in ("render", "bake", "apply_strokes", "Scene.save", "PreparedScene.__init__"):
        assert qual in groups, qual


def test_stub_docstrings_are_the_module_s(ms):
    """Where the stub carries a docstring on a function, it is the module's own text."""
    compared = 0
    problems = []
    for qual, (owner, name, fns) in _declared(ms).items():
        if len(fns) != 1:
            continue
        doc = ast.get_docstring(fns[0], clean=True)
        if doc is None:
            continue
        native = _native_doc(getattr(owner, name), name)
        if " ".join(doc.split()) != " ".join(native.split()):
            problems.append(f"{qual}:\n  stub:   {doc!r}\n  module: {native!r}")
        compared += 1
    assert not problems, "\n".join(problems)
    assert compared >= 5, compared  # the walk read the stub's docstrings


@pytest.mark.parametrize("name", ["MAX_IMAGE_SIDE", "MAX_THREADS", "MAX_SPP", "MAX_DEPTH"])
def test_stub_declares_the_limits(ms, name):
    text = (pathlib.Path(ms.__file__).parent / STUB).read_text()
    assert re.search(rf"^{name}: int$", text, re.M)
    assert isinstance(getattr(ms, name), int) and getattr(ms, name) > 0
