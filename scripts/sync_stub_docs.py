#!/usr/bin/env python3
"""Rewrites the docstrings of bindings/microsculpt/__init__.pyi from the module's own.

    PYTHONPATH=build/bindings python3 scripts/sync_stub_docs.py [--check]

The module's docstrings (pybind11, written once beside each binding in bindings/*.cpp) are
the source; the stub repeats them so editors show them. Every function or method the stub
gives a docstring gets the module's text, wrapped to the stub's line length. --check only
reports the functions whose stub text differs (exit 1); tests/python/test_stubs.py checks
the same thing in the suite.
"""

import ast
import pathlib
import sys
import textwrap

import microsculpt as ms

# The source stub (the build tree and wheels hold copies of it).
STUB = pathlib.Path(__file__).resolve().parents[1] / "bindings" / "microsculpt" / "__init__.pyi"
WIDTH = 100


def module_doc(owner, name):
    doc = getattr(owner, name).__doc__ or ""
    lines = doc.splitlines()
    if lines and lines[0].startswith(name + "("):
        lines = lines[1:]
    return " ".join("\n".join(lines).split())


def main():
    check = "--check" in sys.argv[1:]
    text = STUB.read_text()
    lines = text.splitlines(keepends=True)
    tree = ast.parse(text)
    edits = []  # (first line, last line, replacement), 0-based inclusive
    for node in tree.body:
        owners = [(ms, node)] if isinstance(node, ast.FunctionDef) else []
        if isinstance(node, ast.ClassDef):
            cls = getattr(ms, node.name)
            owners = [(cls, f) for f in node.body if isinstance(f, ast.FunctionDef)]
        for owner, fn in owners:
            doc = ast.get_docstring(fn, clean=True)
            if doc is None or not hasattr(owner, fn.name):
                continue
            want = module_doc(owner, fn.name)
            if " ".join(doc.split()) == want:
                continue
            expr = fn.body[0]
            indent = " " * expr.col_offset
            if len(indent) + len(want) + 6 <= WIDTH:
                new = f'{indent}"""{want}"""\n'
            else:
                body = textwrap.wrap(
                    want,
                    WIDTH,
                    initial_indent=indent + '"""',
                    subsequent_indent=indent,
                    break_on_hyphens=False,
                )
                new = "".join(ln + "\n" for ln in body) + f'{indent}"""\n'
            edits.append((expr.lineno - 1, expr.end_lineno - 1, new, fn.name))
    for first, last, new, name in sorted(edits, reverse=True):
        print(("differs: " if check else "rewrote: ") + name)
        lines[first : last + 1] = [new]
    if check:
        return 1 if edits else 0
    STUB.write_text("".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
