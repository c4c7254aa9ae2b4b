"""The Python module regrasp (tools/python, docs/python.md) against the command line it fronts.

Expectations come from the `regrasp` executable of the same build (REGRASP_CLI), never from the
module itself: its plan.json and trajectory.csv bytes, its --json reports, its error lines.
"""
import json
import re
import os
import pathlib
import threading
import time

import numpy as np
import pytest

import regrasp

# plan.json's one number that differs between any two runs (docs/formats.md §3).
WALL_TIME = re.compile(r'"wall_time_s": [0-9.eE+-]+')

# Shipped scenes and the status each ends with (README "Results on the shipped scenes").
PLANNED = [
    ("scenes/heptagon-contact.yaml", None, "found"),
    ("scenes/hexagon-roll.yaml", None, "found"),
    ("scenes/heptagon.yaml", None, "exhausted"),  # its planner.method: thesis
    ("scenes/heptagon.yaml", "contact", "found"),
]


def without_wall_time(text):
    """The text with its one wall_time_s value masked (asserting there is exactly one)."""
    masked, count = WALL_TIME.subn('"wall_time_s": <masked>', text)
    assert count == 1, f"expected one wall_time_s in plan.json, found {count}"
    return masked


@pytest.fixture(scope="module")
def cli_plans(root, run_cli, tmp_path_factory):
    """(scene, method) -> (plan.json text, trajectory.csv text) written by `regrasp plan`."""
    out = {}
    for scene, method, _ in PLANNED:
        d = tmp_path_factory.mktemp("cli-plan")
        args = ["plan", root / scene, "--out", d] + (["--method", method] if method else [])
        r = run_cli(*args)
        assert r.returncode in (0, 3), r.stderr
        out[(scene, method)] = ((d / "plan.json").read_text(), (d / "trajectory.csv").read_text())
    return out


@pytest.fixture(scope="module")
def module_plans(root):
    """(scene, method) -> regrasp.Plan, the module's plan of the same scene."""
    out = {}
    for scene, method, _ in PLANNED:
        options = {"method": method} if method else {}
        out[(scene, method)] = regrasp.plan(str(root / scene), **options)
    return out


@pytest.mark.parametrize("scene,method,status", PLANNED)
def test_plan_json_is_the_cli_plan_json(cli_plans, module_plans, scene, method, status):
    """plan_json() is the CLI's plan.json byte for byte, apart from the wall_time_s value."""
    cli_json, _ = cli_plans[(scene, method)]
    plan = module_plans[(scene, method)]
    assert plan.status == status
    assert json.loads(cli_json)["status"] == status
    assert without_wall_time(plan.plan_json()) == without_wall_time(cli_json)


@pytest.mark.parametrize("scene,method,status", PLANNED)
def test_trajectory_csv_is_the_cli_trajectory_csv(cli_plans, module_plans, scene, method, status):
    """trajectory_csv() is the CLI's trajectory.csv byte for byte (it has no wall time)."""
    assert module_plans[(scene, method)].trajectory_csv() == cli_plans[(scene, method)][1]


@pytest.mark.parametrize("scene,method,status", PLANNED)
def test_result_fields_match_plan_json(cli_plans, module_plans, scene, method, status):
    """status, message, stats and path equal the CLI plan.json's (wall_time_s: a number >= 0)."""
    doc = json.loads(cli_plans[(scene, method)][0])
    plan = module_plans[(scene, method)]
    assert plan.scene == doc["scene"]
    assert plan.status == doc["status"]
    assert plan.message == doc["message"]
    stats = dict(plan.stats)
    assert stats.pop("wall_time_s") >= 0.0
    expected = dict(doc["stats"])
    expected.pop("wall_time_s")
    assert stats == expected
    assert plan.path == doc["path"]


@pytest.mark.parametrize("scene,method,status", PLANNED)
def test_trajectory_arrays_match_plan_json(cli_plans, module_plans, scene, method, status):
    """t_s, joints_rad and object_pose hold the CLI plan.json's numbers: exactly (tolerance 0),
    because plan.json prints every double so that it parses back to the same double."""
    samples = json.loads(cli_plans[(scene, method)][0])["trajectory"]
    plan = module_plans[(scene, method)]
    n = len(samples)
    assert (n > 0) == (status == "found")
    joints = len(samples[0]["joints_rad"]) if samples else 2  # the shipped hands have 2 joints
    assert plan.t_s.shape == (n,) and plan.t_s.dtype == np.float64
    assert plan.joints_rad.shape == (n, joints)
    assert plan.object_pose.shape == (n, 3)
    if n == 0:
        return
    np.testing.assert_array_equal(plan.t_s, [s["t"] for s in samples])
    np.testing.assert_array_equal(plan.joints_rad, [s["joints_rad"] for s in samples])
    np.testing.assert_array_equal(
        plan.object_pose,
        [[s["object"]["x"], s["object"]["y"], s["object"]["theta_rad"]] for s in samples])
    # theta is wrapped to (-pi, pi], as in plan.json.
    assert np.all(plan.object_pose[:, 2] > -np.pi) and np.all(plan.object_pose[:, 2] <= np.pi)


def test_plan_accepts_a_scene_object_and_text(root, module_plans):
    """A Scene from load_scene or scene_from_yaml plans to the same plan.json as its path."""
    path = root / "scenes/hexagon-roll.yaml"
    expected = without_wall_time(module_plans[("scenes/hexagon-roll.yaml", None)].plan_json())
    from_file = regrasp.load_scene(path)
    from_text = regrasp.scene_from_yaml(path.read_text(), name="roll.yaml")
    assert from_file.name == from_text.name == "hexagon-roll-1-to-2"
    assert from_file.source == str(path) and from_text.source == "roll.yaml"
    assert without_wall_time(regrasp.plan(from_text).plan_json()) == expected


def test_planner_options_are_the_scene_files(root):
    """Scene.planner holds the file's planner: values in the file's units (degrees, seconds)."""
    import yaml
    path = root / "scenes/heptagon-contact.yaml"
    assert regrasp.load_scene(path).planner == yaml.safe_load(path.read_text())["planner"]


def test_keyword_options_plan_as_a_scene_file_with_those_values(root, run_cli, tmp_path):
    """plan(scene, max_nodes=5, spokes=8) is `regrasp plan` of the file saying those values."""
    text = (root / "scenes/heptagon-contact.yaml").read_text()
    text = set_planner_key(set_planner_key(text, "max_nodes", 5), "spokes", 8)
    (tmp_path / "s.yaml").write_text(text)
    r = run_cli("plan", tmp_path / "s.yaml", "--out", tmp_path / "out")
    assert r.returncode == 3, r.stderr  # the node budget runs out
    cli_json = (tmp_path / "out" / "plan.json").read_text()
    plan = regrasp.plan(root / "scenes/heptagon-contact.yaml", max_nodes=5, spokes=8)
    assert plan.status == "budget"
    assert without_wall_time(plan.plan_json()) == without_wall_time(cli_json)


def set_planner_key(text, key, value):
    """Scene file text with planner.<key> set to `value`, spelt as JSON (which is YAML). The
    planner section is the last one in the shipped scenes; a key not there is appended to it."""
    assert re.search(r"^planner:\n(  .*\n)+\Z", text, re.M), "planner is not the last section"
    line = f"  {key}: {json.dumps(value)}\n"
    new, count = re.subn(rf"^  {re.escape(key)}:.*\n", line, text, flags=re.M)
    return new if count else text + line


def cli_error(run_cli, path):
    """The message of `regrasp inspect PATH`'s one stderr line (after "regrasp: error: ")."""
    r = run_cli("inspect", path)
    assert r.returncode == 1
    assert r.stderr.startswith("regrasp: error: ") and r.stderr.endswith("\n")
    assert r.stderr.count("\n") == 1
    return r.stderr[len("regrasp: error: "):-1]


def test_bad_scene_raises_input_error_with_the_cli_message(root, run_cli, tmp_path):
    """A bad scene file: InputError (a ValueError) with the line `regrasp inspect` prints."""
    text = (root / "scenes/heptagon.yaml").read_text().replace(
        "start: {palm_edge: 1, x: 0}", "start: {palm_edge: 9, x: 0}")
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    expected = cli_error(run_cli, bad)
    assert "start.palm_edge" in expected
    with pytest.raises(regrasp.InputError) as e:
        regrasp.load_scene(bad)
    assert str(e.value) == expected
    assert isinstance(e.value, ValueError)
    with pytest.raises(regrasp.InputError) as e:  # plan() and inspect() read it the same way
        regrasp.plan(str(bad))
    assert str(e.value) == expected
    with pytest.raises(regrasp.InputError) as e:  # text with the file's name: the same line
        regrasp.scene_from_yaml(text, name=str(bad))
    assert str(e.value) == expected


def test_missing_file_and_not_yaml(run_cli, tmp_path):
    """A missing file and a file that is not YAML: the CLI's messages."""
    missing = tmp_path / "missing.yaml"
    with pytest.raises(regrasp.InputError) as e:
        regrasp.load_scene(missing)
    assert str(e.value) == cli_error(run_cli, missing)
    junk = tmp_path / "junk.yaml"
    junk.write_text("format: [\n")
    with pytest.raises(regrasp.InputError) as e:
        regrasp.inspect(str(junk))
    assert str(e.value) == cli_error(run_cli, junk)


def test_error_classes():
    """InputError is a ValueError, InternalError a RuntimeError."""
    assert issubclass(regrasp.InputError, ValueError)
    assert issubclass(regrasp.InternalError, RuntimeError)
    assert not issubclass(regrasp.InputError, RuntimeError)


BAD_OPTIONS = [
    ("max_nodes", 0), ("max_nodes", 1.5), ("max_nodes", "100"), ("spokes", 0),
    ("spokes", 361), ("method", "fast"), ("method", 1), ("step_deg", 0), ("step_deg", 46),
    ("min_step_deg", 2.0), ("step_deg", 0.001), ("time_limit_s", -1),
    ("contact_epsilon", 11), ("joint_speed_deg_s", None), ("max_nodes", [1, 2]),
    ("max_nodes", float("nan")), ("speed", 3),
]


@pytest.mark.parametrize("key,value", BAD_OPTIONS)
def test_bad_keyword_option_has_the_scene_readers_message(root, run_cli, tmp_path, key, value):
    """plan(scene, key=value) raises InputError "plan(): planner.KEY: WHAT", WHAT being what
    `regrasp inspect` says of a scene file whose planner.KEY is that value."""
    text = set_planner_key((root / "scenes/heptagon-contact.yaml").read_text(), key, value)
    (tmp_path / "s.yaml").write_text(text)
    cli = cli_error(run_cli, tmp_path / "s.yaml")
    # "<file>:<line>:<column>: planner.<key>: <what>" (or the key path the reader names).
    m = re.match(rf"^{re.escape(str(tmp_path / 's.yaml'))}:\d+:\d+: (planner\.\S+: .*)$", cli)
    assert m, cli
    with pytest.raises(regrasp.InputError) as e:
        regrasp.plan(root / "scenes/heptagon-contact.yaml", **{key: value})
    assert str(e.value) == "plan(): " + m.group(1)


def test_numpy_scalars_are_numbers(root):
    """A numpy integer or float option plans as the Python number does."""
    path = root / "scenes/heptagon-contact.yaml"
    with_numpy = regrasp.plan(path, max_nodes=np.int64(3), time_limit_s=np.float64(60.0))
    with_python = regrasp.plan(path, max_nodes=3, time_limit_s=60.0)
    assert with_numpy.status == "budget"
    assert without_wall_time(with_numpy.plan_json()) == without_wall_time(with_python.plan_json())


def test_inspect_is_the_cli_inspect_json(root, run_cli):
    """inspect() is `regrasp inspect --json`'s document."""
    path = root / "scenes/heptagon.yaml"
    r = run_cli("inspect", path, "--json")
    assert r.returncode == 0, r.stderr
    assert regrasp.inspect(path) == json.loads(r.stdout)
    assert regrasp.inspect(regrasp.load_scene(path)) == json.loads(r.stdout)


@pytest.mark.parametrize("joints,grasp,code", [(["105", "63"], "start", 0),
                                                (["116", "63"], "start", 3),
                                                (["100", "66.5"], "goal", 0)])
def test_step_is_the_cli_step_json(root, run_cli, joints, grasp, code):
    """step() is `regrasp step --json`'s document, plus reached (exit 0) or not (exit 3)."""
    path = root / "scenes/heptagon.yaml"
    r = run_cli("step", path, "--grasp", grasp, "--joints-deg", *joints, "--increment-deg", "0.2",
                "--json")
    assert r.returncode == code, r.stderr
    report = regrasp.step(path, [float(j) for j in joints], grasp=grasp, increment_deg=0.2)
    assert report.pop("reached") == (code == 0)
    assert report == json.loads(r.stdout)


def test_step_input_errors(root, run_cli):
    """step(): a bad target (the CLI's message after its --joints-deg), grasp or increment."""
    path = root / "scenes/heptagon.yaml"
    r = run_cli("step", path, "--joints-deg", "105")
    assert r.returncode == 1
    assert r.stderr.startswith("regrasp: error: --joints-deg: ")
    with pytest.raises(regrasp.InputError) as e:
        regrasp.step(path, [105.0])
    assert str(e.value) == "joints_deg: " + r.stderr[len("regrasp: error: --joints-deg: "):-1]
    with pytest.raises(regrasp.InputError, match=r"^grasp: expected 'start' or 'goal', got 'mid'$"):
        regrasp.step(path, [105.0, 63.0], grasp="mid")
    for bad in (0.0, 10.5, float("nan")):
        with pytest.raises(regrasp.InputError, match=r"^increment_deg: must be > 0 and <= 10, got "):
            regrasp.step(path, [105.0, 63.0], increment_deg=bad)


def test_plan_releases_the_gil(root):
    """While a plan runs, another Python thread keeps running: its longest pause is well under
    the plan's duration (it would be the whole plan with the GIL held)."""
    result = {}
    planner = threading.Thread(
        target=lambda: result.setdefault("plan", regrasp.plan(root / "scenes/heptagon.yaml")))
    ticks = []
    planner.start()
    while planner.is_alive():
        ticks.append(time.perf_counter())
        time.sleep(0.001)
    planner.join()
    duration = result["plan"].stats["wall_time_s"]
    assert duration > 0.2, "the plan is too short to tell"
    longest_pause = max(np.diff(ticks)) if len(ticks) > 1 else duration
    assert longest_pause < duration / 2, (longest_pause, duration)


def test_ctrl_c_cancels_a_plan(root):
    """SIGINT during a plan (pentagon: several seconds) raises KeyboardInterrupt soon after:
    the search is cancelled at its next node expansion, not run to its end."""
    import os
    import signal
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        regrasp.plan(root / "scenes/pentagon.yaml")
    elapsed = time.perf_counter() - start
    timer.join()
    # Had the signal not stopped the search, KeyboardInterrupt would come only after the whole
    # plan: the cancelled call must take well under the whole plan, timed now on this machine
    # (no fixed number of seconds, so a loaded machine does not decide the outcome).
    whole = regrasp.plan(root / "scenes/pentagon.yaml")  # still usable after the interrupt
    assert elapsed < whole.stats["wall_time_s"] / 2, (elapsed, whole.stats["wall_time_s"])


def test_lcm_types_are_in_the_package():
    """The LCM message types come with the package (docs/formats.md §8) and encode as the
    build's lcm-gen types do: the same fingerprint and bytes for the same fields."""
    import importlib.util
    status = regrasp.plan_status_t()
    status.utime, status.request_id, status.state, status.message = 7, "r-1", 3, "exhausted: x"
    data = status.encode()
    assert regrasp.plan_status_t.decode(data).request_id == "r-1"
    lcmtypes = pathlib.Path(os.environ.get("REGRASP_CLI", "build/bin/regrasp")).parent.parent / "lcmtypes"
    spec = importlib.util.spec_from_file_location("built_status", lcmtypes / "regrasp" / "plan_status_t.py")
    built = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(built)
    assert built.plan_status_t.decode(data).encode() == data
    for name in ("cancel_t", "evo_progress_t", "heartbeat_t", "plan_node_t", "plan_request_t",
                 "trajectory_t", "contact_t", "pose2_t", "path_node_t", "trajectory_sample_t"):
        assert hasattr(getattr(regrasp, name), "decode"), name


def test_plans_in_threads_are_the_plans_made_one_by_one(root, module_plans):
    """Two plans running at once in two threads (the GIL released) give the plans made alone."""
    scenes = ["scenes/hexagon-roll.yaml", "scenes/heptagon-contact.yaml"]
    results = {}
    threads = [threading.Thread(target=lambda s=s: results.setdefault(s, regrasp.plan(root / s)))
               for s in scenes]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for s in scenes:
        assert (without_wall_time(results[s].plan_json())
                == without_wall_time(module_plans[(s, None)].plan_json()))
