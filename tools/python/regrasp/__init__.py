"""regrasp from Python: read a scene, inspect its grasps, step the mechanics, plan.

The engine itself runs in this process (the extension module ``regrasp._core``, built by the
project's CMake from tools/python); nothing is run as a subprocess. The files and reports are
those of the command line (docs/formats.md), made by the same writers, so
``regrasp.plan(path).plan_json()`` is the ``plan.json`` that ``regrasp plan PATH --out DIR``
writes (``stats.wall_time_s`` aside, which no two runs share). See docs/python.md.

    import regrasp
    p = regrasp.plan("scenes/heptagon-contact.yaml")
    p.status                 # 'found'
    p.joints_rad.shape       # (samples, joints), radians
    p.object_pose[-1]        # x, y, theta_rad of the object at the goal grasp, world frame

Units are those of docs/formats.md: scene lengths, forces in |g_ext|, seconds; radians in every
result (keys and attributes end in ``_rad``), degrees where a scene file uses them (``_deg``).

Errors: bad input (a scene, an option) raises :class:`InputError` (a ``ValueError``) with the
message the command line prints after ``regrasp: error:``; a bug in regrasp raises
:class:`InternalError` (a ``RuntimeError``). Expected outcomes are results, not exceptions: a
plan that is ``exhausted``, a step that stops early.
"""
import json as _json
import os as _os

from ._core import InputError, InternalError, Plan, Scene, __version__
from . import _core

# The LCM message types (docs/formats.md §8), copied into the package by the build.
from .cancel_t import cancel_t
from .contact_t import contact_t
from .evo_progress_t import evo_progress_t
from .heartbeat_t import heartbeat_t
from .path_node_t import path_node_t
from .plan_node_t import plan_node_t
from .plan_request_t import plan_request_t
from .plan_status_t import plan_status_t
from .pose2_t import pose2_t
from .trajectory_sample_t import trajectory_sample_t
from .trajectory_t import trajectory_t

__all__ = ["InputError", "InternalError", "Plan", "Scene", "__version__", "load_scene",
           "scene_from_yaml", "inspect", "step", "plan", "cancel_t", "contact_t", "evo_progress_t",
           "heartbeat_t", "path_node_t", "plan_node_t", "plan_request_t", "plan_status_t", "pose2_t",
           "trajectory_sample_t", "trajectory_t"]


def load_scene(path):
    """Reads and validates a scene file (``regrasp.scene/1``, docs/formats.md §1).

    Raises InputError with the scene reader's message, ``<path>:<line>:<column>: <key.path>:
    <what is wrong>``, the line ``regrasp inspect PATH`` prints after ``regrasp: error:``.
    """
    return _core.load_scene(_os.fspath(path))


def scene_from_yaml(text, name="<yaml>"):
    """Parses and validates scene YAML text; ``name`` stands for the file in messages."""
    return _core.scene_from_yaml(text, name)


def _scene(scene_or_path):
    if isinstance(scene_or_path, Scene):
        return scene_or_path
    if isinstance(scene_or_path, (str, bytes, _os.PathLike)):
        return load_scene(scene_or_path)
    raise TypeError(f"expected a regrasp.Scene or a scene file path, got {type(scene_or_path).__name__}")


def inspect(scene):
    """The start and goal grasps of a scene: the ``regrasp.inspect/1`` document as a dict.

    ``scene`` is a Scene or a scene file path. The dict is ``json.loads`` of what
    ``regrasp inspect SCENE --json`` prints (docs/formats.md §2): ``grasps.start`` and
    ``grasps.goal`` each
    with ``joints_rad``, ``object`` (x, y, theta_rad), ``contacts`` (with forces in |g_ext|),
    ``cf`` and ``grasp`` (form_closure, force_closure or unstable).
    """
    return _json.loads(_core.inspect_json(_scene(scene)))


def step(scene, joints_deg, *, grasp="start", increment_deg=0.1):
    """Moves the fingers quasi-statically from a grasp toward ``joints_deg``, like ``regrasp step``.

    ``joints_deg``: one target angle per joint, degrees (joint order of docs/formats.md);
    ``grasp``: ``"start"`` or ``"goal"``; ``increment_deg``: the largest joint increment, in
    (0, 10] degrees. Returns the ``regrasp.step/1`` document as a dict (docs/formats.md §4) with
    one more key, ``reached``: True when the target was reached (the command's exit 0), False
    when the motion stopped early (exit 3; ``outcome`` and ``message`` say why).
    Raises InputError for a bad grasp name, increment or target (wrong joint count, outside the
    joint limits).
    """
    text, reached = _core.step_json(_scene(scene), [float(d) for d in joints_deg], grasp,
                                    float(increment_deg))
    report = _json.loads(text)
    report["reached"] = reached
    return report


def _yaml_scalar(value):
    # JSON is YAML: a number, string, bool or list keeps its type, and the scene reader judges it.
    if hasattr(value, "item") and not isinstance(value, (list, tuple, dict)):
        value = value.item()  # a numpy scalar
    return _json.dumps(value)


def plan(scene, **options):
    """Plans the regrasp from the scene's start grasp to its goal grasp (``regrasp plan``).

    ``scene`` is a Scene or a scene file path. Keyword options override the scene's
    ``planner:`` keys, in the scene file's names and units (docs/formats.md §1): ``method``
    ("thesis" or "contact"), ``spokes``, ``contact_epsilon``, ``step_deg``, ``min_step_deg``,
    ``max_nodes``, ``time_limit_s``, ``joint_speed_deg_s``. They are checked by the scene reader
    itself, with its rules and messages: ``plan(s, max_nodes=0)`` raises InputError
    ``plan(): planner.max_nodes: <what the reader says of max_nodes: 0 in a scene file>``, and an
    unknown keyword is refused as an unknown planner key.

    Returns a :class:`Plan`: ``status`` ('found', 'exhausted' or 'budget'), ``message``,
    ``stats`` (dict), ``path``, the trajectory as numpy arrays ``t_s`` (N,), ``joints_rad``
    (N, joints) and ``object_pose`` (N, 3: x, y, theta_rad), and ``plan_json()`` /
    ``trajectory_csv()``, the texts ``regrasp plan`` writes. The GIL is released while planning;
    Ctrl-C cancels the search at its next node expansion (checked at most every 0.1 s)
    and raises KeyboardInterrupt.
    """
    s = _scene(scene)
    if options:
        s = s._with_planner([(key, _json.dumps(key), _yaml_scalar(value))
                            for key, value in options.items()])
    return _core.plan(s)
