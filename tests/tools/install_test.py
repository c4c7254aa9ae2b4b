#!/usr/bin/env python3
"""The installed package (cmake/install.cmake), end to end:

1. `cmake --install BUILD --prefix TMP/prefix` for the build under test; the layout of
   docs/formats.md ("Installed files") is there: every layer's archive and public headers, the
   generated LCM headers and Python types, the CMake package files, the programs;
   no installed text file names the build tree, nor the source tree (the recorded venv aside),
   and the installed programs' RUNPATH names no build directory;
2. regraspConfigVersion.cmake accepts a request for the same major.minor version and refuses the
   next minor and, below 1.0, the previous one (0.x: SameMinorVersion);
3. tests/testdata/consumer (a project of its own) configures against the prefix with
   -DCMAKE_PREFIX_PATH=TMP/prefix only (no lcm_DIR, no other hint; CMAKE_PREFIX_PATH, lcm_DIR
   and regrasp_DIR cleared from the environment), builds with the build's C++ compiler and plans
   scenes/heptagon-contact.yaml: it prints `found`, and its plan.json is `regrasp plan`'s
   (apart from wall_time_s), its trajectory.csv the same bytes; its every_layer, linking
   regrasp::app and regrasp::app_reach (every layer, statically, with their private
   dependencies), runs;
4. the prefix moved elsewhere as a whole (the old path gone): its bin/regrasp plans the scene
   for that comparison, bin/regrasp --help, bin/regrasp-logger --help and bin/regrasp-plot --help
   (also through a symbolic link in another directory) exit 0; REGRASP_PYTHON overrides the
   recorded Python (a missing one is refused, exit 1, naming REGRASP_PYTHON).

Usage: install_test.py CMAKE BUILD_DIR PROJECT_ROOT CXX_COMPILER GENERATOR [MAKE_PROGRAM]
Prints one line per check and "install checks: K failures"; exits non-zero when K > 0.
"""
import os
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile
import time

SCENE = "scenes/heptagon-contact.yaml"  # found by the contact method
# Environment variables that would give find_package a hint the test must not rely on.
HINTS = ("CMAKE_PREFIX_PATH", "lcm_DIR", "regrasp_DIR", "regrasp_ROOT", "lcm_ROOT")

failures = []


def check(ok, what, detail=""):
    print(("ok   " if ok else "FAIL ") + what + (f"\n     {detail}" if not ok and detail else ""))
    if not ok:
        failures.append(what)
    return ok


def run(args, timeout, env=None, cwd=None):
    """Runs args; returns (exit status, stdout, stderr), status None on a timeout or when the
    program cannot be started (the reason in stderr)."""
    start = time.monotonic()
    try:
        r = subprocess.run([str(a) for a in args], capture_output=True, text=True, timeout=timeout,
                           env=env, cwd=cwd)
        status, out, err = r.returncode, r.stdout, r.stderr
    except subprocess.TimeoutExpired as e:
        status, out, err = None, "", f"timed out after {timeout} s: {e}"
    except OSError as e:
        status, out, err = None, "", f"cannot run: {e}"
    print(f"     ({time.monotonic() - start:.1f} s) {' '.join(str(a) for a in args)}")
    return status, out, err


def tail(text, lines=25):
    return "\n     ".join(text.strip().splitlines()[-lines:])


def without_wall_time(text):
    return re.sub(r'"wall_time_s": [^,\n}]*', '"wall_time_s": 0', text)


def cache_value(build, key):
    m = re.search(rf"^{re.escape(key)}:[A-Z]+=(.*)$", (build / "CMakeCache.txt").read_text(), re.M)
    return m.group(1) if m else None


def layers(root):
    """Every regrasp_layer(NAME ...) of engine/*/CMakeLists.txt."""
    names = []
    for cmake in sorted((root / "engine").glob("*/CMakeLists.txt")):
        names += re.findall(r"regrasp_layer\(\s*([a-z_]+)", cmake.read_text())
    return names


def check_layout(prefix, root):
    expected = ["lib/cmake/regrasp/regraspConfig.cmake", "lib/cmake/regrasp/regraspConfigVersion.cmake",
                "lib/cmake/regrasp/regraspTargets.cmake", "bin/regrasp", "bin/regrasp-logger",
                "bin/regrasp-plot", "include/regrasp/plan_status_t.hpp",
                "share/regrasp/python/regrasp_plot.py", "share/regrasp/python/plot_batch.py",
                "share/regrasp/python/plot_reach.py", "share/regrasp/python/geometry_model.py",
                "share/regrasp/python/plotting/cli.py", "share/regrasp/python/regrasp/__init__.py",
                "share/regrasp/python/regrasp/plan_status_t.py"]
    expected += [f"lib/libregrasp_{name}.a" for name in layers(root)]
    expected += [f"include/{h.relative_to(h.parents[2]).as_posix()}"
                 for h in sorted((root / "engine").glob("*/include/regrasp/*/*.h"))]
    missing = [e for e in expected if not (prefix / e).is_file()]
    check(not missing, f"the prefix holds the {len(expected)} expected files", f"missing: {missing}")
    for program in ("bin/regrasp", "bin/regrasp-logger", "bin/regrasp-plot"):
        if (prefix / program).is_file():
            check(os.access(prefix / program, os.X_OK), f"{program} is executable")


def check_no_tree_paths(prefix, build, root, venv):
    """No installed text file names the build tree or (the recorded venv aside) the source tree;
    the programs' RUNPATH names no build directory."""
    bad = []
    trees = {str(build.resolve()), str(build), str(root.resolve()), str(root)}
    venvs = sorted({str(venv), str(venv.resolve())}, key=len, reverse=True)
    for path in sorted(p for p in prefix.rglob("*") if p.is_file()):
        try:
            text = path.read_text()
        except UnicodeDecodeError:
            continue  # archives and programs: their RUNPATH below
        for v in venvs:
            text = text.replace(v, "<venv>")
        bad += [f"{path.relative_to(prefix)} names {t}" for t in trees if t in text]
    check(not bad, "no installed text file names the build or source tree", "; ".join(bad))
    if shutil.which("readelf"):
        for program in ("regrasp", "regrasp-logger"):
            status, out, err = run(["readelf", "-d", prefix / "bin" / program], 60)
            rpath = " ".join(re.findall(r"\((?:RUNPATH|RPATH)\).*\[(.*)\]", out))
            check(status == 0 and str(build) not in rpath and str(build.resolve()) not in rpath,
                  f"bin/{program}'s RUNPATH names no build directory: [{rpath}]", err)


def check_version_file(cmake, prefix, version, tmp):
    major, minor = version.split(".")[:2]
    script = tmp / "version_check.cmake"
    requests = [(f"{major}.{minor}", "TRUE"), (f"{major}.{int(minor) + 1}", "FALSE")]
    if int(minor) > 0:  # what SameMajorVersion would accept
        requests.append((f"{major}.{int(minor) - 1}", "FALSE" if major == "0" else "TRUE"))
    for request, want in requests:
        script.write_text(f'set(PACKAGE_FIND_VERSION "{request}")\n'
                          f'string(REPLACE "." ";" parts "{request}")\n'
                          'list(GET parts 0 PACKAGE_FIND_VERSION_MAJOR)\n'
                          'list(GET parts 1 PACKAGE_FIND_VERSION_MINOR)\n'
                          'set(PACKAGE_FIND_VERSION_COUNT 2)\n'
                          f'include("{prefix}/lib/cmake/regrasp/regraspConfigVersion.cmake")\n'
                          'message("compatible=${PACKAGE_VERSION_COMPATIBLE}")\n')
        status, out, err = run([cmake, "-P", script], 60)
        got = re.search(r"compatible=(\S*)", err)
        check(got is not None and (got.group(1) == want or (want == "FALSE" and got.group(1) == "")),
              f"version {version} {'accepts' if want == 'TRUE' else 'refuses'} a request for {request}",
              err.strip())


def main():
    if len(sys.argv) not in (6, 7):
        sys.exit(__doc__)
    cmake, cxx, generator = sys.argv[1], sys.argv[4], sys.argv[5]
    build, root = pathlib.Path(sys.argv[2]).absolute(), pathlib.Path(sys.argv[3]).absolute()
    make_program = sys.argv[6] if len(sys.argv) == 7 else ""
    version = cache_value(build, "CMAKE_PROJECT_VERSION")
    venv = pathlib.Path(cache_value(build, "REGRASP_VENV") or root / ".venv")
    env = {k: v for k, v in os.environ.items() if k not in HINTS}
    with tempfile.TemporaryDirectory(prefix="regrasp-install-") as tmp:
        tmp = pathlib.Path(tmp)
        prefix = tmp / "prefix"
        status, out, err = run([cmake, "--install", build, "--prefix", prefix], 600)
        if not check(status == 0, f"cmake --install {build} --prefix {prefix}", tail(out + err)):
            return
        check_layout(prefix, root)
        check_no_tree_paths(prefix, build, root, venv)
        if version:
            check_version_file(cmake, prefix, version, tmp)
        else:
            check(False, "CMAKE_PROJECT_VERSION in the build's CMakeCache.txt")

        consumer = tmp / "consumer-build"
        configure = [cmake, "-S", root / "tests" / "testdata" / "consumer", "-B", consumer, "-G", generator,
                     f"-DCMAKE_PREFIX_PATH={prefix}", f"-DCMAKE_CXX_COMPILER={cxx}", "-DCMAKE_BUILD_TYPE=Release"]
        if make_program:
            configure.append(f"-DCMAKE_MAKE_PROGRAM={make_program}")
        status, out, err = run(configure, 300, env=env)
        if not check(status == 0, "the consumer project configures against the prefix", tail(out + err)):
            return
        found_at = cache_value(consumer, "regrasp_DIR")
        check(found_at == str(prefix / "lib" / "cmake" / "regrasp"),
              f"find_package(regrasp) used the prefix's package: {found_at}")
        status, out, err = run([cmake, "--build", consumer], 900, env=env)
        if not check(status == 0, "the consumer project builds", tail(out + err)):
            return
        ours = tmp / "consumer-plan"
        status, out, err = run([consumer / "consumer", root / SCENE, ours], 900)
        check(status == 0 and out.strip() == "found", f"the consumer plans {SCENE}: {out.strip()!r}",
              f"exit {status}: {tail(err)}")
        made = tmp / "every-layer-dir"
        status, out, err = run([consumer / "every_layer", made], 120)
        check(status == 0 and out.strip() == "ok" and made.is_dir(),
              "the consumer's every_layer (regrasp::app and app_reach, all layers below) links and runs",
              f"exit {status}: {tail(out + err)}")

        moved = tmp / "elsewhere" / "regrasp-moved"
        moved.parent.mkdir()
        prefix.rename(moved)
        check(not prefix.exists(), f"the prefix moved to {moved}")
        bin_dir = moved / "bin"
        theirs = tmp / "cli-plan"
        status, out, err = run([bin_dir / "regrasp", "plan", root / SCENE, "--out", theirs], 900)
        if check(status == 0, f"the moved bin/regrasp plan {SCENE} exits 0 (found)", f"exit {status}: {tail(err)}") \
                and (ours / "plan.json").is_file():
            a, b = (ours / "plan.json").read_text(), (theirs / "plan.json").read_text()
            check(without_wall_time(a) == without_wall_time(b),
                  "the consumer's plan.json is regrasp plan's (apart from wall_time_s)",
                  f"compare {ours}/plan.json with {theirs}/plan.json")
            check((ours / "trajectory.csv").read_bytes() == (theirs / "trajectory.csv").read_bytes(),
                  "the consumer's trajectory.csv is regrasp plan's")

        for program in ("regrasp", "regrasp-logger", "regrasp-plot"):
            status, out, err = run([bin_dir / program, "--help"], 120)
            check(status == 0 and "usage" in out.lower(), f"the moved bin/{program} --help exits 0 with a usage",
                  f"exit {status}: {tail(out + err)}")
        link_dir = tmp / "links"
        link_dir.mkdir()
        (link_dir / "regrasp-plot").symlink_to(bin_dir / "regrasp-plot")
        status, out, err = run([link_dir / "regrasp-plot", "--help"], 120)
        check(status == 0 and "usage" in out.lower(), "regrasp-plot --help through a symbolic link exits 0",
              f"exit {status}: {tail(out + err)}")
        status, out, err = run([bin_dir / "regrasp-plot", "--help"], 120,
                               env=dict(env, REGRASP_PYTHON=sys.executable))
        check(status == 0, f"REGRASP_PYTHON={sys.executable} regrasp-plot --help exits 0", tail(out + err))
        status, out, err = run([bin_dir / "regrasp-plot", "--help"], 120,
                               env=dict(env, REGRASP_PYTHON=str(tmp / "no-such-python")))
        check(status == 1 and "REGRASP_PYTHON" in err,
              "REGRASP_PYTHON naming no Python: regrasp-plot exits 1 naming REGRASP_PYTHON",
              f"exit {status}: {tail(out + err)}")


if __name__ == "__main__":
    main()
    print(f"install checks: {len(failures)} failures")
    sys.exit(1 if failures else 0)
