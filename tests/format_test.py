#!/usr/bin/env python3
"""Checks that every C++ file of the project is formatted as the checked-in .clang-format says:
`clang-format --dry-run --Werror` over engine/, tools/, tests/ and lcmtypes/ (*.h, *.hpp, *.cc),
build trees and the virtualenv left out. A file that is not formatted is named with its first
offending line; `clang-format -i FILE` fixes it.

Also runs a self-test first, so the check itself is known to catch a violation: in a temporary
tree with the project's .clang-format, a file with a 120-column line and one with a misplaced
brace must fail, and the same files after `clang-format -i` must pass.

Usage: format_test.py PROJECT_ROOT [CLANG_FORMAT]
"""
import pathlib
import shutil
import subprocess
import sys
import tempfile

DIRS = ("engine", "tools", "tests", "lcmtypes")
SUFFIXES = (".h", ".hpp", ".cc")
SKIP = {"build", ".venv", "__pycache__"}
CHUNK = 40


def sources(root: pathlib.Path):
    out = []
    for d in DIRS:
        base = root / d
        if not base.is_dir():
            continue
        for path in sorted(base.rglob("*")):
            rel = path.relative_to(root)
            if path.suffix in SUFFIXES and path.is_file() and not SKIP.intersection(rel.parts):
                out.append(path)
    return out


def unformatted(clang_format: str, root: pathlib.Path, files):
    """(file, first diagnostic line) of each file clang-format would change."""
    bad = []
    for i in range(0, len(files), CHUNK):
        chunk = files[i:i + CHUNK]
        res = subprocess.run([clang_format, "--dry-run", "--Werror", *map(str, chunk)], cwd=root,
                             capture_output=True, text=True, timeout=600)
        if res.returncode == 0:
            continue
        first = {}
        for line in res.stderr.splitlines():
            for f in chunk:
                if line.startswith(str(f) + ":") and f not in first:
                    first[f] = line
        if not first:  # a failure that names no file: report it whole
            raise SystemExit(f"format_test: {clang_format} failed: {res.stderr.strip()[:2000]}")
        bad.extend(sorted(first.items()))
    return bad


def self_test(clang_format: str, root: pathlib.Path):
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        shutil.copy(root / ".clang-format", tmp / ".clang-format")
        (tmp / "engine").mkdir()
        long_line = tmp / "engine" / "long.cc"
        long_line.write_text("int f() { return " + " + ".join(["1"] * 40) + "; }\n")
        brace = tmp / "engine" / "brace.h"
        brace.write_text("struct S\n{\n  int x;\n};\n")
        good = tmp / "engine" / "good.cc"
        good.write_text("int g() { return 1; }\n")
        files = sources(tmp)
        got = {f.name for f, _ in unformatted(clang_format, tmp, files)}
        if got != {"long.cc", "brace.h"}:
            raise SystemExit(f"format_test self-test: expected long.cc and brace.h flagged, got {sorted(got)}")
        subprocess.run([clang_format, "-i", str(long_line), str(brace)], check=True, timeout=60)
        if unformatted(clang_format, tmp, files):
            raise SystemExit("format_test self-test: files still flagged after clang-format -i")


def main():
    if len(sys.argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    root = pathlib.Path(sys.argv[1]).resolve()
    clang_format = sys.argv[2] if len(sys.argv) > 2 else "clang-format"
    if shutil.which(clang_format) is None:
        print(f"format_test: {clang_format} not found (tools/apt-packages.txt lists it; run `make setup`)",
              file=sys.stderr)
        return 1
    self_test(clang_format, root)
    files = sources(root)
    bad = unformatted(clang_format, root, files)
    for f, line in bad:
        where = line.split(": ", 1)[0]
        print(f"not formatted: {where}")
    print(f"format_test: {len(files)} C++ files, {len(bad)} not formatted")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
