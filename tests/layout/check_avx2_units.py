#!/usr/bin/env python3
"""The AVX2 units of the batch kernels (core/*/src/*_avx2.cpp, built with -mavx2) define no
global or weak code but their own entry points (namespaces `*_avx2::`) and the AVX2 lane
operations (`simd::Avx2::`, which no baseline unit can compile), so that no inline function
or template they compile with AVX2 instructions can be the copy the linker keeps for the
baseline code (util/simd.h). Data (constant tables, the personality reference) may be
shared. ctest: avx2_units.

    python3 tests/layout/check_avx2_units.py LIBRARY.a ...

Reads each static library's members with `nm --defined-only -C`; exit status 1 when a member
*_avx2.cpp.o defines other global or weak code, or when no such member is found at all
(on x86-64 the build always makes them: core/CMakeLists.txt).
"""

import subprocess
import sys


def main():
    members, problems = set(), []
    for lib in sys.argv[1:]:
        out = subprocess.run(
            ["nm", "--defined-only", "-C", "-A", lib], capture_output=True, text=True, check=True
        ).stdout
        for line in out.splitlines():
            # "lib.a:member.o:0000000000000000 T name(args)"
            head, _, rest = line.partition(" ")
            parts = head.split(":")
            if len(parts) < 3 or not parts[1].endswith("_avx2.cpp.o"):
                continue
            members.add(parts[1])
            kind, _, name = rest.partition(" ")
            if kind not in ("T", "W", "w", "i"):
                continue  # local code, or data
            scope = name.split("(")[0]
            if "_avx2::" not in scope and "simd::Avx2::" not in scope:
                problems.append(f"{parts[1]}: {kind} {name}")
    if not members:
        print("FAIL: no *_avx2.cpp.o member in " + " ".join(sys.argv[1:]))
        return 1
    for p in problems:
        print("FAIL: global code outside the entry points: " + p)
    if problems:
        return 1
    print(
        f"PASS: {len(members)} AVX2 units export only their entry points: "
        + ", ".join(sorted(members))
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
