"""The closing summary of scripts/test.sh: how many tests ran, failed and were skipped, and
for every skip the group it belongs to and why, so that a missing dependency (dask, node,
the glTF validator, ../shared/data) cannot silently turn a group into skips.

Reads the JUnit reports of one run from DIR (build/test-results): ctest.xml (every ctest
test: the C++ gtest cases one by one and the pytest groups as one test each) and one
<group>.xml per pytest group (cli, python, serve, layout, python-installed). Strict
expected failures (the bad-input corpus's known gaps) are counted apart from skips.

Usage: python3 scripts/test_summary.py DIR
"""

import collections
import pathlib
import re
import sys
import xml.etree.ElementTree as ET


def cases(path):
    root = ET.parse(path).getroot()
    yield from root.iter("testcase")


def gtest_skip_reason(out):
    """The message after gtest's "Skipped" line, or the last line before "[  SKIPPED ]"."""
    lines = [l.strip() for l in (out or "").splitlines()]
    for i, line in enumerate(lines):
        if line.endswith(": Skipped") and i + 1 < len(lines):
            return lines[i + 1]
    return "skipped (no reason given)"


def pytest_skip_reason(skipped):
    message = skipped.get("message", "") or (skipped.text or "")
    # pytest writes "Skipped: reason"; the location is in the element's text.
    return re.sub(r"^Skipped: ", "", message.strip()) or "skipped (no reason given)"


def summarise(results):
    skips = collections.Counter()  # (group, reason) -> count
    totals = collections.Counter()
    ctest = results / "ctest.xml"
    groups = {p.stem: p for p in results.glob("*.xml") if p.name != "ctest.xml"}
    if ctest.exists():
        for case in cases(ctest):
            name, status = case.get("name"), case.get("status")
            if name in groups:
                continue  # a pytest group: counted case by case from its own report
            totals["ctest"] += 1
            if status == "fail":
                totals["failed"] += 1
            elif status in ("notrun", "disabled") or case.find("skipped") is not None:
                out = case.findtext("system-out")
                skips[("C++", gtest_skip_reason(out))] += 1
    for group, path in sorted(groups.items()):
        for case in cases(path):
            totals["pytest"] += 1
            skipped = case.find("skipped")
            if case.find("failure") is not None or case.find("error") is not None:
                totals["failed"] += 1
            elif skipped is not None and skipped.get("type") == "pytest.xfail":
                totals["xfail"] += 1
            elif skipped is not None:
                skips[(group, pytest_skip_reason(skipped))] += 1
    return totals, skips


def main():
    results = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "build/test-results")
    if not results.is_dir():
        print(f"test summary: no reports in {results}")
        return
    totals, skips = summarise(results)
    print(
        f"test summary: {totals['ctest']} C++ tests and {totals['pytest']} pytest tests, "
        f"{totals['failed']} failed, {sum(skips.values())} skipped, "
        f"{totals['xfail']} expected failures (known gaps)"
    )
    if not skips:
        print("test summary: nothing was skipped")
    for (group, reason), n in sorted(skips.items()):
        print(f"test summary: skipped {n:3d} in {group}: {reason}")


if __name__ == "__main__":
    main()
