#!/usr/bin/env python3
"""docs/schema/regrasp.scene-1.json against the scene reader: every shipped scene (the
`format: regrasp.scene/1` files in scenes/) and a few generated ones validate; planted bad scenes
(an unknown key, a wrong type, an out-of-range value, ...) are refused both by the schema, at the
same key path, and by `regrasp inspect` (exit 1 naming that path); planted good variants (defaults
left out, values at the ends of their ranges) are accepted by both.

Needs the `jsonschema` package (pinned in tools/requirements.txt; `make setup` installs it into
.venv) and PyYAML. The YAML is loaded with YAML 1.2 core-schema rules, as the engine reads it
(PyYAML's default is YAML 1.1: `010` octal, `yes` a boolean, `1e3` a string) and duplicate keys
are refused.

Usage: scene_schema_test.py REGRASP SOURCE_DIR
"""
import copy
import json
import math
import pathlib
import re
import sys
import tempfile

import yaml

from tool_test_support import check, finish, run_program

try:
    import jsonschema
except ImportError:
    print("scene_schema_test: needs the Python package jsonschema (tools/requirements.txt); "
          "run `make setup` to install it into .venv", file=sys.stderr)
    sys.exit(1)

SCHEMA_PATH = "docs/schema/regrasp.scene-1.json"


class Yaml12Loader(yaml.SafeLoader):
    """SafeLoader with YAML 1.2 core-schema scalars and no duplicate keys."""


Yaml12Loader.yaml_implicit_resolvers = {
    first: [(tag, rx) for tag, rx in resolvers
            if tag not in ("tag:yaml.org,2002:bool", "tag:yaml.org,2002:int",
                           "tag:yaml.org,2002:float", "tag:yaml.org,2002:null")]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()}
for _tag, _pattern, _first in [
        ("tag:yaml.org,2002:null", r"^(?:~|null|Null|NULL|)$", ["~", "n", "N", ""]),
        ("tag:yaml.org,2002:bool", r"^(?:true|True|TRUE|false|False|FALSE)$", list("tTfF")),
        ("tag:yaml.org,2002:int", r"^[-+]?[0-9]+$", list("-+0123456789")),
        ("tag:yaml.org,2002:float",
         r"^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?"
         r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$", list("-+.0123456789"))]:
    Yaml12Loader.add_implicit_resolver(_tag, re.compile(_pattern), _first)


def _int(loader, node):
    return int(loader.construct_scalar(node))


def _float(loader, node):
    value = float(loader.construct_scalar(node).lower().replace(".inf", "inf").replace(".nan", "nan"))
    if not math.isfinite(value):
        raise yaml.constructor.ConstructorError(None, None, "non-finite number (not in a scene)", node.start_mark)
    return value


def _bool(loader, node):
    return loader.construct_scalar(node).lower() == "true"


def _mapping(loader, node, deep=False):
    seen = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if key in seen:
            raise yaml.constructor.ConstructorError(None, None, f"duplicate key {key!r}", key_node.start_mark)
        seen.add(key)
    return loader.construct_mapping(node, deep=deep)


Yaml12Loader.add_constructor("tag:yaml.org,2002:int", _int)
Yaml12Loader.add_constructor("tag:yaml.org,2002:float", _float)
Yaml12Loader.add_constructor("tag:yaml.org,2002:bool", _bool)
Yaml12Loader.add_constructor("tag:yaml.org,2002:map", _mapping)


def load_yaml(text):
    return yaml.load(text, Loader=Yaml12Loader)


def dotted(path):
    """A jsonschema path (deque of keys and indices) written as the reader writes key paths."""
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def schema_errors(validator, scene):
    """Every error, the nested ones (oneOf, allOf, $ref) included, as (key path, message)."""
    found = []

    def walk(errors):
        for e in errors:
            found.append((dotted(e.absolute_path), e.message))
            walk(e.context)
    walk(validator.iter_errors(scene))
    return found


def under(key_path, error_path):
    """True when error_path is key_path or one of its parents (an unknown key is the parent's error)."""
    return error_path == "" or key_path == error_path or key_path.startswith((error_path + ".", error_path + "["))


def at(scene, path):
    """The mapping or list holding the last key of a dotted path, and that key ("a.b[1].c")."""
    parts = [int(p) if p.isdigit() else p for p in re.findall(r"[^.\[\]]+", path)]
    node = scene
    for p in parts[:-1]:
        node = node[p]
    return node, parts[-1]


def setting(path, value):
    def edit(scene):
        node, key = at(scene, path)
        node[key] = value
    return edit


def removing(path):
    def edit(scene):
        node, key = at(scene, path)
        del node[key]
    return edit


def both(*edits):
    def edit(scene):
        for e in edits:
            e(scene)
    return edit


# (what, edit of the base scene, the key path both the reader and the schema must name).
BAD = [
    ("unknown top-level key", setting("colour", "red"), "colour"),
    ("misspelt planner key", setting("planner.spokess", 12), "planner.spokess"),
    ("unknown link key", setting("hand.fingers[0].links[0].lenght", 60), "hand.fingers[0].links[0].lenght"),
    ("quoted number", setting("planner.spokes", "12"), "planner.spokes"),
    ("scalar for a pair", setting("gravity", 1.0), "gravity"),
    ("three coordinates for a vertex", setting("hand.palm.polygon[0]", [-50, -10, 0]), "hand.palm.polygon[0]"),
    ("boolean for a number", setting("start.x", True), "start.x"),
    ("mapping for a list", setting("hand.fingers", {"name": "right"}), "hand.fingers"),
    ("non-integral integer key", setting("planner.max_nodes", 1.5), "planner.max_nodes"),
    ("spokes 0", setting("planner.spokes", 0), "planner.spokes"),
    ("contact_epsilon above 10", setting("planner.contact_epsilon", 11), "planner.contact_epsilon"),
    ("step_deg 0", setting("planner.step_deg", 0), "planner.step_deg"),
    ("joint limit beyond 360", setting("hand.fingers[0].limits_deg", [20, 400]), "hand.fingers[0].limits_deg[1]"),
    ("absurdly large coordinate", setting("hand.fingers[1].base", [2e6, 0]), "hand.fingers[1].base[0]"),
    ("two-sided regular polygon", setting("object", {"regular": {"sides": 2, "circumradius": 20}}), "object.regular.sides"),
    ("negative link length", setting("hand.fingers[0].links[0].length", -60), "hand.fingers[0].links[0].length"),
    ("zero gravity", setting("gravity", [0, 0]), "gravity"),
    ("name with a slash", setting("name", "a/b"), "name"),
    ("unknown planner method", setting("planner.method", "thesys"), "planner.method"),
    ("missing goal", removing("goal"), "goal"),
    ("missing palm polygon", removing("hand.palm.polygon"), "hand.palm.polygon"),
    ("object with polygon and regular",
     setting("object", {"regular": {"sides": 7, "circumradius": 22},
                        "polygon": [[0, 0], [10, 0], [0, 10]]}), "object"),
    ("rest_deg on links[0]", setting("hand.fingers[0].links[0].rest_deg", 0), "hand.fingers[0].links[0].rest_deg"),
    ("default min_step_deg above step_deg", setting("planner.step_deg", 0.001), "planner.step_deg"),
    ("other format version", setting("format", "regrasp.scene/2"), "format"),
]

_SECOND_LINK = {"length": 30, "polygon": [[0, -2.5], [30, -2.5], [30, 2.5], [0, 2.5]]}

# Variants both must accept.
GOOD = [
    ("optional keys left out", both(removing("description"), removing("gravity"), removing("planner"),
                                    removing("start.x"), removing("goal.x"))),
    ("object given as a polygon",
     setting("object", {"polygon": [[20, -20], [20, 20], [-20, 20], [-20, -20]]})),
    ("planner values at the ends of their ranges",
     setting("planner", {"method": "thesis", "spokes": 360, "contact_epsilon": 0.05, "step_deg": 45,
                         "min_step_deg": 45, "max_nodes": 10000000, "time_limit_s": 1e6,
                         "joint_speed_deg_s": 1e-3})),
    ("integral float for an integer key", setting("planner.spokes", 12.0)),
    ("second link with default limits and rest_deg at -180",
     setting("hand.fingers[0].links[1]", dict(_SECOND_LINK, rest_deg=-180))),
    ("second link with its own limits around 0", setting("hand.fingers[0].links[1]", dict(_SECOND_LINK, limits_deg=[-10, 350]))),
]


def main():
    regrasp, source = sys.argv[1], pathlib.Path(sys.argv[2])
    schema = json.loads((source / SCHEMA_PATH).read_text())
    jsonschema.Draft202012Validator.check_schema(schema)
    validator = jsonschema.Draft202012Validator(schema)

    # Every shipped scene validates (scenes/ also holds reaching experiments and studies).
    shipped = []
    for path in sorted((source / "scenes").glob("*.yaml")):
        data = load_yaml(path.read_text())
        if isinstance(data, dict) and data.get("format") == "regrasp.scene/1":
            shipped.append(path.name)
            problems = schema_errors(validator, data)
            check(not problems, f"{path.name}: the schema refuses a shipped scene: {problems[:3]}")
    check(len(shipped) >= 10, f"only {len(shipped)} shipped scenes found in scenes/: {shipped}")

    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        # Scenes regrasp writes itself (io::WriteSceneFile) validate too.
        gen = run_program(regrasp, "gen-scenes", "--count", 4, "--seed", 11, "--out", tmp / "gen")
        check(gen.returncode == 0, f"gen-scenes: exit {gen.returncode}: {gen.stderr.strip()}")
        written = sorted((tmp / "gen").glob("*.yaml"))
        check(len(written) == 4, f"gen-scenes wrote {len(written)} scenes, expected 4")
        for path in written:
            problems = schema_errors(validator, load_yaml(path.read_text()))
            check(not problems, f"gen-scenes {path.name}: the schema refuses it: {problems[:3]}")

        base_scene = load_yaml((source / "scenes" / "two-link.yaml").read_text())
        # The base has every section, two-link fingers and a regular object.
        for what, edit, key_path in BAD:
            scene = copy.deepcopy(base_scene)
            edit(scene)
            path = tmp / "bad.yaml"
            path.write_text(yaml.safe_dump(scene, sort_keys=False))
            problems = schema_errors(validator, load_yaml(path.read_text()))
            check(problems, f"bad scene '{what}': the schema accepts it")
            check(any(under(key_path, p) for p, _ in problems),
                  f"bad scene '{what}': no schema error at {key_path} or above: {problems[:3]}")
            result = run_program(regrasp, "inspect", path)
            check(result.returncode == 1, f"bad scene '{what}': regrasp inspect exit {result.returncode}, expected 1")
            check(f": {key_path}: " in result.stderr,
                  f"bad scene '{what}': regrasp does not name {key_path}: {result.stderr.strip()!r}")
            print(f"refused: {what}: {result.stderr.strip()}")

        for what, edit in GOOD:
            scene = copy.deepcopy(base_scene)
            edit(scene)
            path = tmp / "good.yaml"
            path.write_text(yaml.safe_dump(scene, sort_keys=False))
            problems = schema_errors(validator, load_yaml(path.read_text()))
            check(not problems, f"good scene '{what}': the schema refuses it: {problems[:3]}")
            result = run_program(regrasp, "inspect", path)
            check(result.returncode == 0,
                  f"good scene '{what}': regrasp inspect exit {result.returncode}: {result.stderr.strip()!r}")

        # The loader holds the YAML rules the schema cannot: duplicate keys and non-finite numbers.
        for what, text in [("duplicate key", "format: regrasp.scene/1\nname: a\nname: b\n"),
                           ("non-finite number", "format: regrasp.scene/1\ngravity: [.nan, -1]\n")]:
            try:
                load_yaml(text)
                check(False, f"the YAML 1.2 loader accepts a {what}")
            except yaml.YAMLError:
                pass
        check(load_yaml("a: 010\nb: 1e3\nc: yes\n") == {"a": 10, "b": 1000.0, "c": "yes"},
              "the loader does not read YAML 1.2 core scalars")

    print(f"{len(shipped)} shipped scenes, {len(BAD)} bad and {len(GOOD)} good variants")
    return finish("scene schema")


if __name__ == "__main__":
    sys.exit(main())
