#!/usr/bin/env python3
"""Checks the dependency rule written in the README's codemap:

    base <- geometry <- contact <- mechanics <- planner <- io <- tools
    base <- geometry <- reach <- io

* a layer's files include regrasp headers of its own layer or of layers below it only
  (reach sits beside contact..planner: it may include geometry only, io may include it, and
  contact, mechanics and planner must not);
* each library's third-party dependencies stay in the layers that own them
  (CGAL: geometry; Box2D: contact and reach; Ipopt, Clp: mechanics; yaml-cpp, nlohmann, LCM: io);
* no third-party library type appears in a public header (engine/<layer>/include), Eigen aside;
* each layer's CMake PUBLIC_DEPS name only lower layers;
* every public header has its test file, tests/<layer>/<header>_test.cc.

Usage: layering_test.py PROJECT_ROOT. Also runs a self-test on a synthetic tree with planted
violations, so the checker itself is known to catch them.
"""
import pathlib
import re
import sys
import tempfile

LAYERS = ["base", "geometry", "contact", "mechanics", "planner", "reach", "io"]
# The layers each layer may use (its own aside): a partial order, not a chain.
BELOW = {
    "base": set(),
    "geometry": {"base"},
    "contact": {"base", "geometry"},
    "mechanics": {"base", "geometry", "contact"},
    "planner": {"base", "geometry", "contact", "mechanics"},
    "reach": {"base", "geometry"},
    "io": {"base", "geometry", "contact", "mechanics", "planner", "reach"},
}
OWNERS = {  # include prefix -> the layers allowed to include it (in src/ only)
    "CGAL/": {"geometry"},
    "box2d/": {"contact", "reach"},
    "coin/": {"mechanics"},
    "IpIpoptApplication": {"mechanics"},
    "yaml-cpp/": {"io"},
    "nlohmann/": {"io"},
    "lcm/": {"io"},
}
# Generated LCM types (lcmtypes/regrasp/*.lcm -> "regrasp/<name>_t.hpp") belong to io too.
GENERATED_LCM = re.compile(r"regrasp/[a-z0-9_]+_t\.hpp$")
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^>"]+)[>"]', re.M)
PUBLIC_DEPS = re.compile(r"PUBLIC_DEPS([^\n)]*)")


def violations(root: pathlib.Path):
    found = []
    for layer in LAYERS:
        base = root / "engine" / layer
        for path in sorted(base.rglob("*")):
            if path.suffix not in (".h", ".cc"):
                continue
            public = "include" in path.relative_to(base).parts
            for inc in INCLUDE.findall(path.read_text()):
                rel = path.relative_to(root)
                if GENERATED_LCM.match(inc):
                    if public:
                        found.append(f"{rel}: public header includes generated LCM type '{inc}'")
                    elif layer != "io":
                        found.append(f"{rel}: LCM type '{inc}' belongs to the io layer, not {layer}")
                    continue
                m = re.match(r"regrasp/([a-z_]+)/", inc)
                if m:
                    other = m.group(1)
                    if other not in LAYERS:
                        found.append(f"{rel}: includes unknown layer '{inc}'")
                    elif other != layer and other not in BELOW[layer]:
                        found.append(f"{rel}: {layer} must not include {other} ('{inc}')")
                    continue
                for prefix, owner in OWNERS.items():
                    if inc.startswith(prefix):
                        if public:
                            found.append(f"{rel}: public header includes third-party '{inc}'")
                        elif layer not in owner:
                            owners = " and ".join(sorted(owner))
                            found.append(f"{rel}: '{inc}' belongs to the {owners} layer, not {layer}")
        cmake = base / "CMakeLists.txt"
        if cmake.exists():
            for deps in PUBLIC_DEPS.findall(cmake.read_text()):
                for dep in re.findall(r"regrasp::([a-z_]+)", deps):
                    if dep in LAYERS and dep not in BELOW[layer]:
                        found.append(f"engine/{layer}/CMakeLists.txt: {layer} must not depend on {dep}")
    return found


def missing_tests(root: pathlib.Path):
    """Every public header engine/<layer>/include/regrasp/<layer>/<name>.h has
    tests/<layer>/<name>_test.cc."""
    missing = []
    for layer in LAYERS:
        for header in sorted((root / "engine" / layer / "include").rglob("*.h")):
            test = root / "tests" / layer / f"{header.stem}_test.cc"
            if not test.exists():
                missing.append(f"{header.relative_to(root)} has no {test.relative_to(root)}")
    return missing


def self_test():
    with tempfile.TemporaryDirectory() as tmp:
        root = pathlib.Path(tmp)
        for layer in LAYERS:
            (root / "engine" / layer / "include" / "regrasp" / layer).mkdir(parents=True)
            (root / "engine" / layer / "src").mkdir(parents=True)
        (root / "engine/geometry/src/bad.cc").write_text('#include "regrasp/planner/scene.h"\n')
        (root / "engine/contact/include/regrasp/contact/bad.h").write_text("#include <box2d/b2_math.h>\n")
        (root / "engine/io/src/bad.cc").write_text("#include <box2d/box2d.h>\n")
        (root / "engine/mechanics/src/ok.cc").write_text('#include "regrasp/contact/contact.h"\n')
        (root / "engine/planner/src/lcm.cc").write_text('#include "regrasp/plan_node_t.hpp"\n')
        (root / "engine/contact/CMakeLists.txt").write_text("regrasp_layer(contact PUBLIC_DEPS regrasp::planner)\n")
        # The reach branch: reach may use geometry (and Box2D in src/) only; io may use reach;
        # contact..planner must not.
        (root / "engine/reach/src/ok.cc").write_text(
            '#include "regrasp/geometry/vec2.h"\n#include <box2d/box2d.h>\n')
        (root / "engine/io/src/ok_reach.cc").write_text('#include "regrasp/reach/trial.h"\n')
        (root / "engine/reach/src/bad.cc").write_text('#include "regrasp/contact/contact.h"\n')
        (root / "engine/planner/src/bad.cc").write_text('#include "regrasp/reach/trial.h"\n')
        (root / "engine/reach/include/regrasp/reach/bad.h").write_text("#include <box2d/box2d.h>\n")
        (root / "engine/reach/CMakeLists.txt").write_text("regrasp_layer(reach PUBLIC_DEPS regrasp::mechanics)\n")
        # base is the lowest layer: it includes no other layer, and every layer may include it.
        (root / "engine/base/src/bad.cc").write_text('#include "regrasp/geometry/vec2.h"\n')
        (root / "engine/geometry/src/ok_base.cc").write_text('#include "regrasp/base/check.h"\n')
        (root / "engine/base/CMakeLists.txt").write_text("regrasp_layer(base PUBLIC_DEPS regrasp::geometry)\n")
        got = violations(root)
        assert len(got) == 11, got
        assert any("base must not include geometry" in v for v in got), got
        assert any("base must not depend on geometry" in v for v in got), got
        assert any("belongs to the io layer, not planner" in v for v in got), got
        # contact/bad.h and reach/bad.h
        assert len(missing_tests(root)) == 2, missing_tests(root)
        assert any("reach/bad.h has no" in m for m in missing_tests(root)), missing_tests(root)
        assert any("geometry must not include planner" in v for v in got), got
        assert sum("public header includes third-party" in v for v in got) == 2, got
        assert any("belongs to the contact and reach layer, not io" in v for v in got), got
        assert any("contact must not depend on planner" in v for v in got), got
        assert any("reach must not include contact" in v for v in got), got
        assert any("planner must not include reach" in v for v in got), got
        assert any("reach must not depend on mechanics" in v for v in got), got


def main():
    self_test()
    root = pathlib.Path(sys.argv[1])
    found = violations(root) + missing_tests(root)
    for v in found:
        print("layering violation:", v)
    files = sum(1 for layer in LAYERS for p in (root / "engine" / layer).rglob("*") if p.suffix in (".h", ".cc"))
    print(f"checked {files} engine files: {len(found)} violations")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
