#!/usr/bin/env python3
"""Checks the dependency rule written in the README's codemap:

    base <- geometry <- contact <- mechanics <- planner <- formats <- bus <- app <- tools
    base <- geometry <- reach;  formats + reach <- formats_reach;  bus + reach <- bus_reach;
    app + formats_reach + bus_reach <- app_reach

* a library's files include regrasp headers of its own library or of libraries below it only.
  A library is a CMake target; engine/<dir>/CMakeLists.txt says which files make it up
  (formats_reach, bus_reach and app_reach live in engine/formats, engine/bus and engine/app
  beside formats, bus and app; a header belongs to the target that compiles its .cc, else to the
  directory's own target).
  reach sits beside contact..planner: it may include base and geometry only; only
  formats_reach, bus_reach, app_reach (and the tools) may include it, so the planner's programs
  never link the Box2D arms;
* each third-party library stays in the libraries that own it (Nettle: base; CGAL: geometry;
  Box2D: contact and reach; Ipopt, Clp: mechanics; yaml-cpp: formats (and bus, for a request's
  scene name);
  nlohmann: formats and app; LCM: bus; the generated LCM types: bus and app);
* no third-party library type appears in a public header (engine/<dir>/include), Eigen aside;
* each target's CMake deps (PUBLIC_DEPS, PRIVATE_DEPS) name only lower libraries;
* every public header has its test file, tests/<dir>/<header>_test.cc.

Usage: layering_test.py PROJECT_ROOT. Also runs a self-test on a synthetic tree with planted
violations, so the checker itself is known to catch them.
"""
import pathlib
import re
import sys
import tempfile

DIRS = ["base", "geometry", "contact", "mechanics", "planner", "reach", "formats", "bus", "app"]
PLANNER_STACK = {"base", "geometry", "contact", "mechanics", "planner"}
# The libraries each library may use (its own aside): a partial order, not a chain.
BELOW = {
    "base": set(),
    "geometry": {"base"},
    "contact": {"base", "geometry"},
    "mechanics": {"base", "geometry", "contact"},
    "planner": {"base", "geometry", "contact", "mechanics"},
    "reach": {"base", "geometry"},
    "formats": PLANNER_STACK,
    "formats_reach": PLANNER_STACK | {"formats", "reach"},
    "bus": PLANNER_STACK | {"formats"},
    "bus_reach": PLANNER_STACK | {"formats", "bus", "reach"},
    "app": PLANNER_STACK | {"formats", "bus"},
    "app_reach": PLANNER_STACK | {"formats", "bus", "app", "reach", "formats_reach", "bus_reach"},
}
LIBRARIES = list(BELOW)
OWNERS = {  # include prefix -> the libraries allowed to include it (in src/ only)
    "nettle/": {"base"},
    "CGAL/": {"geometry"},
    "box2d/": {"contact", "reach"},
    "coin/": {"mechanics"},
    "IpIpoptApplication": {"mechanics"},
    "yaml-cpp/": {"formats", "formats_reach", "bus"},
    "nlohmann/": {"formats", "formats_reach", "app"},
    "lcm/": {"bus"},
}
# Generated LCM types (lcmtypes/regrasp/*.lcm -> "regrasp/<name>_t.hpp").
GENERATED_LCM = re.compile(r"regrasp/[a-z0-9_]+_t\.hpp$")
GENERATED_LCM_OWNERS = {"bus", "bus_reach", "app"}
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^>"]+)[>"]', re.M)
LAYER_CALL = re.compile(r"regrasp_layer\(\s*([a-z_]+)(.*?)\)", re.S)
KEYWORDS = ("SOURCES", "PUBLIC_DEPS", "PRIVATE_DEPS")


def targets_of(root: pathlib.Path, d: str):
    """The regrasp_layer calls of engine/<d>/CMakeLists.txt: name -> {keyword: [words]}."""
    cmake = root / "engine" / d / "CMakeLists.txt"
    out = {}
    if not cmake.exists():
        return out
    for m in LAYER_CALL.finditer(cmake.read_text()):
        parts, key = {k: [] for k in KEYWORDS}, None
        for word in m.group(2).split():
            if word in KEYWORDS:
                key = word
            elif key:
                parts[key].append(word)
        out[m.group(1)] = parts
    return out


def target_map(root: pathlib.Path):
    """(dir, file stem) -> library, for every source a CMake target lists; others default to dir."""
    owner = {}
    for d in DIRS:
        for name, parts in targets_of(root, d).items():
            for src in parts["SOURCES"]:
                owner[(d, pathlib.PurePosixPath(src).stem)] = name
    return owner


def library_of(owner, d: str, stem: str) -> str:
    return owner.get((d, stem), d)


def violations(root: pathlib.Path):
    found = []
    owner = target_map(root)
    for d in DIRS:
        base = root / "engine" / d
        for path in sorted(base.rglob("*")):
            if path.suffix not in (".h", ".cc"):
                continue
            lib = library_of(owner, d, path.stem)
            public = "include" in path.relative_to(base).parts
            rel = path.relative_to(root)
            for inc in INCLUDE.findall(path.read_text()):
                if GENERATED_LCM.match(inc):
                    if public:
                        found.append(f"{rel}: public header includes generated LCM type '{inc}'")
                    elif lib not in GENERATED_LCM_OWNERS:
                        owners = " and ".join(sorted(GENERATED_LCM_OWNERS))
                        found.append(f"{rel}: LCM type '{inc}' belongs to the {owners} libraries, not {lib}")
                    continue
                m = re.match(r"regrasp/([a-z_]+)/([A-Za-z0-9_]+)\.h", inc)
                if m:
                    if m.group(1) not in DIRS:
                        found.append(f"{rel}: includes unknown library '{inc}'")
                        continue
                    other = library_of(owner, m.group(1), m.group(2))
                    if other != lib and other not in BELOW[lib]:
                        found.append(f"{rel}: {lib} must not include {other} ('{inc}')")
                    continue
                for prefix, owners in OWNERS.items():
                    if inc.startswith(prefix):
                        if public:
                            found.append(f"{rel}: public header includes third-party '{inc}'")
                        elif lib not in owners:
                            names = " and ".join(sorted(owners))
                            found.append(f"{rel}: '{inc}' belongs to the {names} libraries, not {lib}")
        for name, parts in targets_of(root, d).items():
            for dep in re.findall(r"regrasp::([a-z_]+)", " ".join(parts["PUBLIC_DEPS"] + parts["PRIVATE_DEPS"])):
                if dep in LIBRARIES and dep not in BELOW.get(name, set()):
                    found.append(f"engine/{d}/CMakeLists.txt: {name} must not depend on {dep}")
    return found


def missing_tests(root: pathlib.Path):
    """Every public header engine/<dir>/include/regrasp/<dir>/<name>.h has
    tests/<dir>/<name>_test.cc."""
    missing = []
    for d in DIRS:
        for header in sorted((root / "engine" / d / "include").rglob("*.h")):
            test = root / "tests" / d / f"{header.stem}_test.cc"
            if not test.exists():
                missing.append(f"{header.relative_to(root)} has no {test.relative_to(root)}")
    return missing


def self_test():
    with tempfile.TemporaryDirectory() as tmp:
        root = pathlib.Path(tmp)
        for d in DIRS:
            (root / "engine" / d / "include" / "regrasp" / d).mkdir(parents=True)
            (root / "engine" / d / "src").mkdir(parents=True)

        def plant(rel, text):
            (root / rel).write_text(text)

        expected = [  # (file, text, the violation it must produce, or None for a legal file)
            ("engine/geometry/src/bad.cc", '#include "regrasp/planner/scene.h"\n', "geometry must not include planner"),
            ("engine/contact/include/regrasp/contact/bad.h", "#include <box2d/b2_math.h>\n", "public header includes third-party"),
            ("engine/formats/src/bad_box2d.cc", "#include <box2d/box2d.h>\n", "belongs to the contact and reach libraries, not formats"),
            ("engine/mechanics/src/ok.cc", '#include "regrasp/contact/contact.h"\n', None),
            ("engine/planner/src/lcm.cc", '#include "regrasp/plan_node_t.hpp"\n', "belongs to the app and bus and bus_reach libraries, not planner"),
            # The reach branch: reach may use base and geometry (and Box2D in src/) only; only the
            # _reach libraries may use reach; contact..planner, formats, bus and app must not.
            ("engine/reach/src/ok.cc", '#include "regrasp/geometry/vec2.h"\n#include <box2d/box2d.h>\n', None),
            ("engine/formats/src/reach_files.cc", '#include "regrasp/reach/trial.h"\n', None),
            ("engine/reach/src/bad.cc", '#include "regrasp/contact/contact.h"\n', "reach must not include contact"),
            ("engine/planner/src/bad.cc", '#include "regrasp/reach/trial.h"\n', "planner must not include reach"),
            ("engine/formats/src/bad_reach.cc", '#include "regrasp/reach/trial.h"\n', "formats must not include reach"),
            ("engine/app/src/bad_reach.cc", '#include "regrasp/reach/search.h"\n', "app must not include reach"),
            ("engine/reach/include/regrasp/reach/bad.h", "#include <box2d/box2d.h>\n", "public header includes third-party"),
            # base is the lowest library: it includes no other, and every library may include it.
            ("engine/base/src/bad.cc", '#include "regrasp/geometry/vec2.h"\n', "base must not include geometry"),
            ("engine/geometry/src/ok_base.cc", '#include "regrasp/base/check.h"\n', None),
            # formats and bus sit below app; formats below bus; third-party libraries stay put.
            ("engine/formats/src/bad_app.cc", '#include "regrasp/app/daemon.h"\n', "formats must not include app"),
            ("engine/formats/src/bad_bus.cc", '#include "regrasp/bus/bus.h"\n', "formats must not include bus"),
            ("engine/bus/src/bad.cc", '#include "regrasp/app/batch.h"\n#include "regrasp/formats/plan_stats.h"\n', "bus must not include app"),
            ("engine/planner/src/bad_formats.cc", '#include "regrasp/formats/scene_file.h"\n', "planner must not include formats"),
            ("engine/app/src/ok.cc", '#include "regrasp/bus/bus.h"\n#include "regrasp/formats/scene_file.h"\n#include <nlohmann/json.hpp>\n', None),
            ("engine/app/src/bad_yaml.cc", "#include <yaml-cpp/yaml.h>\n", "'yaml-cpp/yaml.h' belongs to the bus and formats and formats_reach libraries, not app"),
            ("engine/formats/src/bad_lcm.cc", "#include <lcm/lcm-cpp.hpp>\n", "'lcm/lcm-cpp.hpp' belongs to the bus libraries, not formats"),
            ("engine/formats/src/bad_nettle.cc", "#include <nettle/sha2.h>\n", "'nettle/sha2.h' belongs to the base libraries, not formats"),
            ("engine/base/src/ok_nettle.cc", "#include <nettle/sha2.h>\n", None),
            ("engine/bus/src/evolve_messages.cc", '#include "regrasp/reach/search.h"\n#include "regrasp/evo_progress_t.hpp"\n', None),
            ("engine/base/include/regrasp/base/files.h", "#include <string>\n", None),
            # app_reach (beside app) may use the reach libraries; app itself and bus_reach may not
            # use it, and it may not use the generated LCM types.
            ("engine/app/src/evolve_run.cc",
             '#include "regrasp/reach/search.h"\n#include "regrasp/formats/evolve_files.h"\n'
             '#include "regrasp/bus/evolve_messages.h"\n#include "regrasp/app/daemon.h"\n', None),
            ("engine/app/src/bad_app_reach.cc", '#include "regrasp/app/evolve_run.h"\n',
             "app must not include app_reach"),
            ("engine/bus/src/bad_app_reach.cc", '#include "regrasp/app/evolve_run.h"\n',
             "bus must not include app_reach"),
            ("engine/app/src/evolve_study.cc", '#include "regrasp/evo_progress_t.hpp"\n',
             "belongs to the app and bus and bus_reach libraries, not app_reach"),
        ]
        for rel, text, _ in expected:
            plant(rel, text)
        plant("engine/contact/CMakeLists.txt", "regrasp_layer(contact PUBLIC_DEPS regrasp::planner)\n")
        plant("engine/reach/CMakeLists.txt", "regrasp_layer(reach PUBLIC_DEPS regrasp::mechanics)\n")
        plant("engine/base/CMakeLists.txt", "regrasp_layer(base PUBLIC_DEPS regrasp::geometry)\n")
        plant("engine/formats/CMakeLists.txt",
              "regrasp_layer(formats\n  SOURCES src/ok.cc\n  PUBLIC_DEPS regrasp::planner\n"
              "  PRIVATE_DEPS regrasp::app yaml-cpp)\n"
              "regrasp_layer(formats_reach\n  SOURCES\n    src/reach_files.cc\n"
              "  PUBLIC_DEPS regrasp::formats regrasp::reach)\n")
        plant("engine/bus/CMakeLists.txt",
              "regrasp_layer(bus SOURCES src/bus.cc PUBLIC_DEPS regrasp::planner regrasp::formats)\n"
              "regrasp_layer(bus_reach SOURCES src/evolve_messages.cc PUBLIC_DEPS regrasp::bus regrasp::reach)\n")
        plant("engine/app/CMakeLists.txt", "regrasp_layer(app PUBLIC_DEPS regrasp::bus regrasp::reach)\n"
              "regrasp_layer(app_reach SOURCES src/evolve_run.cc src/evolve_study.cc\n"
              "  PUBLIC_DEPS regrasp::formats_reach regrasp::bus_reach regrasp::app)\n")
        cmake_expected = ["contact must not depend on planner", "reach must not depend on mechanics",
                          "base must not depend on geometry", "formats must not depend on app",
                          "app must not depend on reach"]
        got = violations(root)
        wanted = [w for _, _, w in expected if w] + cmake_expected
        assert len(got) == len(wanted), "\n".join(got)
        for w in wanted:
            assert any(w in v for v in got), (w, got)
        # Public headers without a test: contact/bad.h, reach/bad.h, base/files.h.
        missing = missing_tests(root)
        assert len(missing) == 3, missing
        assert any("base/files.h has no tests/base/files_test.cc" in m for m in missing), missing
        assert any("reach/bad.h has no" in m for m in missing), missing


def main():
    self_test()
    root = pathlib.Path(sys.argv[1])
    found = violations(root) + missing_tests(root)
    for v in found:
        print("layering violation:", v)
    files = sum(1 for d in DIRS for p in (root / "engine" / d).rglob("*") if p.suffix in (".h", ".cc"))
    print(f"checked {files} engine files: {len(found)} violations")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
