// regrasp._core: the engine behind the Python package regrasp (tools/python/regrasp/__init__.py,
// docs/python.md). A front end like the command line: scenes are read and validated by
// formats/scene_file.h, plans made by planner::PlanScene and written by formats/plan_file.h, so
// the module's plan.json is the command line's, byte for byte (wall_time_s aside).
//
// Errors: base::InputError becomes regrasp.InputError (a ValueError) and base::InternalError
// regrasp.InternalError (a RuntimeError), each with the engine's message, the one the command
// line prints after "regrasp: error: " (InputError) or "regrasp: " (InternalError).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <cstddef>
#include <optional>
#include <regex>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "regrasp/base/check.h"
#include "regrasp/base/number_text.h"
#include "regrasp/base/version.h"
#include "regrasp/formats/plan_file.h"
#include "regrasp/formats/report.h"
#include "regrasp/formats/scene_file.h"
#include "regrasp/formats/scene_writer.h"
#include "regrasp/geometry/hand.h"
#include "regrasp/geometry/pose2.h"
#include "regrasp/mechanics/grasp_condition.h"
#include "regrasp/mechanics/quasi_static.h"
#include "regrasp/planner/inspect.h"
#include "regrasp/planner/plan.h"
#include "regrasp/planner/planner.h"
#include "regrasp/planner/scene.h"

namespace py = pybind11;

namespace {

using regrasp::base::InputError;

// The source name of the document PyScene::WithPlanner reads: its messages name the option as
// "plan(): planner.<key>: <what>" (the scene reader's "<file>:<line>:<column>: " replaced).
constexpr std::string_view kOptionsSource = "plan()";

// A scene and the name its messages use (the file's path, or the name given with its text).
struct PyScene {
  regrasp::planner::Scene scene;
  std::string source;

  int num_joints() const { return regrasp::geometry::Hand(scene.hand).num_joints(); }

  // The scene's `planner:` values as the scene file spells them (degrees, seconds, ...): the
  // values of SceneYaml's planner section, whose degree texts read back to the same radians.
  py::dict PlannerDict() const {
    const std::string yaml = regrasp::formats::SceneYaml(scene);
    const std::size_t at = yaml.rfind("\nplanner:\n");
    REGRASP_DEMAND(at != std::string::npos);
    py::dict out;
    std::size_t line = at + std::string_view("\nplanner:\n").size();
    while (line < yaml.size()) {
      const std::size_t end = yaml.find('\n', line);
      const std::string text = yaml.substr(line, end - line);
      line = end + 1;
      const std::size_t colon = text.find(": ");
      REGRASP_DEMAND(text.rfind("  ", 0) == 0 && colon != std::string::npos);
      const std::string key = text.substr(2, colon - 2);
      const std::string value = text.substr(colon + 2);
      if (key == "method") {
        out[py::str(key)] = value;
      } else if (key == "spokes" || key == "max_nodes") {
        out[py::str(key)] = std::stoll(value);
      } else {
        out[py::str(key)] = std::stod(value);
      }
    }
    return out;
  }

  // This scene with `overrides` (scene key, YAML key text, YAML value text) in place of its
  // planner values, read by the scene reader (formats::ParseScene) from the scene's complete
  // text (formats::SceneYaml) with those lines replaced: the same rules and messages as a scene
  // file. A scene read from a file or text reads back equal (scene_writer.h), so planning the
  // result is planning a scene file that says these values.
  PyScene WithPlanner(
      const std::vector<std::tuple<std::string, std::string, std::string>>& overrides) const {
    const std::string yaml = regrasp::formats::SceneYaml(scene);
    const std::size_t at = yaml.rfind("\nplanner:\n");
    REGRASP_DEMAND(at != std::string::npos);
    const std::size_t body = at + std::string_view("\nplanner:\n").size();
    std::string text = yaml.substr(0, body);
    std::size_t line = body;
    while (line < yaml.size()) {
      const std::size_t end = yaml.find('\n', line) + 1;
      const std::string_view current(yaml.data() + line, end - line);
      bool replaced = false;
      for (const auto& [key, key_yaml, value_yaml] : overrides)
        replaced = replaced || current.rfind("  " + key + ": ", 0) == 0;
      if (!replaced) text += current;
      line = end;
    }
    for (const auto& [key, key_yaml, value_yaml] : overrides)
      text += "  " + key_yaml + ": " + value_yaml + "\n";
    try {
      return PyScene{regrasp::formats::ParseScene(text, kOptionsSource), source};
    } catch (const InputError& e) {
      // "plan():12:17: planner.max_nodes: ..." -> "plan(): planner.max_nodes: ...".
      static const std::regex location(R"(^plan\(\):\d+:\d+: )");
      throw InputError(std::regex_replace(e.what(), location,
                                          "plan(): ", std::regex_constants::format_first_only));
    }
  }
};

PyScene LoadScene(const std::string& path) {
  return PyScene{regrasp::formats::LoadSceneFile(path), path};
}

PyScene SceneFromYaml(const std::string& text, const std::string& name) {
  return PyScene{regrasp::formats::ParseScene(text, name), name};
}

// An InputError of the planner's grasp building, prefixed with the scene's source as
// `regrasp inspect` prefixes it with the file (`step` and `plan` do not).
template <typename F>
auto NamingScene(const PyScene& s, F&& f) {
  try {
    return f();
  } catch (const InputError& e) {
    throw InputError(s.source + ": " + e.what());
  }
}

// regrasp.inspect/1 (formats::InspectJson), the text `regrasp inspect SCENE --json` prints.
std::string InspectJson(const PyScene& s) {
  return NamingScene(
      s, [&] { return regrasp::formats::InspectJson(regrasp::planner::InspectScene(s.scene)); });
}

// regrasp.step/1 (formats::StepJson) and whether the target was reached, as
// `regrasp step SCENE --grasp GRASP --joints-deg ... --increment-deg D --json`.
std::pair<std::string, bool> StepJson(const PyScene& s, const std::vector<double>& joints_deg,
                                      const std::string& grasp, double increment_deg) {
  const std::optional<regrasp::planner::SceneEnd> end = regrasp::planner::ParseSceneEnd(grasp);
  if (!end) throw InputError("grasp: expected 'start' or 'goal', got '" + grasp + "'");
  if (!(increment_deg > 0.0 && increment_deg <= regrasp::planner::kMaxStepIncrementDeg))
    throw InputError("increment_deg: must be > 0 and <= " +
                     regrasp::base::FormatNumber(regrasp::planner::kMaxStepIncrementDeg) +
                     ", got " + regrasp::base::FormatNumber(increment_deg));
  std::vector<double> target;
  for (double d : joints_deg) target.push_back(regrasp::geometry::DegToRad(d));
  if (const std::string problem =
          regrasp::planner::StepTargetProblem(regrasp::geometry::Hand(s.scene.hand), target);
      !problem.empty())
    throw InputError("joints_deg: " + problem);
  const regrasp::planner::StepReport report = regrasp::planner::StepScene(
      s.scene, *end, target, regrasp::geometry::DegToRad(increment_deg));
  return {regrasp::formats::StepJson(report),
          report.outcome == regrasp::mechanics::MotionOutcome::kReached};
}

// A plan and the joint count of its scene's hand (the width of an empty trajectory's arrays).
struct PyPlan {
  regrasp::planner::Plan plan;
  int num_joints = 0;

  py::dict Stats() const {
    const regrasp::planner::PlanStats& s = plan.stats;
    py::dict d;
    d["nodes_start_tree"] = s.nodes_start_tree;
    d["nodes_goal_tree"] = s.nodes_goal_tree;
    d["cf_transitions"] = s.cf_transitions;
    d["steps"] = s.steps;
    d["wall_time_s"] = s.wall_time_s;
    d["joint_path_rad"] = s.joint_path_rad;
    d["method"] = s.method;
    return d;
  }

  py::list Path() const {
    py::list out;
    for (const regrasp::planner::PathNode& n : plan.path) {
      py::dict d;
      d["tree"] = std::string(regrasp::planner::ToString(n.tree));
      d["node"] = n.node;
      d["cf"] = n.cf;
      d["grasp"] = std::string(regrasp::mechanics::ToString(n.grasp));
      out.append(d);
    }
    return out;
  }

  py::array_t<double> Times() const {
    py::array_t<double> a(static_cast<py::ssize_t>(plan.trajectory.size()));
    auto v = a.mutable_unchecked<1>();
    for (std::size_t i = 0; i < plan.trajectory.size(); ++i) v(i) = plan.trajectory[i].t_s;
    return a;
  }

  py::array_t<double> Joints() const {
    const auto n = static_cast<py::ssize_t>(plan.trajectory.size());
    py::array_t<double> a({n, static_cast<py::ssize_t>(num_joints)});
    auto v = a.mutable_unchecked<2>();
    for (py::ssize_t i = 0; i < n; ++i) {
      const std::vector<double>& q = plan.trajectory[i].state.joints_rad;
      REGRASP_DEMAND(static_cast<int>(q.size()) == num_joints);
      for (int k = 0; k < num_joints; ++k) v(i, k) = q[k];
    }
    return a;
  }

  // x, y, theta_rad per sample: the object's pose in the world, theta wrapped to (-pi, pi] as
  // plan.json writes it.
  py::array_t<double> ObjectPoses() const {
    const auto n = static_cast<py::ssize_t>(plan.trajectory.size());
    py::array_t<double> a({n, py::ssize_t{3}});
    auto v = a.mutable_unchecked<2>();
    for (py::ssize_t i = 0; i < n; ++i) {
      const regrasp::geometry::Pose2& X_WO = plan.trajectory[i].state.X_WO;
      v(i, 0) = X_WO.translation().x;
      v(i, 1) = X_WO.translation().y;
      v(i, 2) = regrasp::geometry::WrapAngle(X_WO.angle_rad());
    }
    return a;
  }
};

// Plans with the GIL released. Every 100 ms (at a node expansion) the GIL is taken back for a
// moment to run Python's signal handlers: a KeyboardInterrupt cancels the search and is raised
// once PlanScene has returned.
PyPlan Plan(const PyScene& s) {
  std::atomic<bool> cancel{false};
  bool interrupted = false;
  auto next_check = std::chrono::steady_clock::now();
  regrasp::planner::PlanOptions options;
  options.cancel = &cancel;
  options.on_expand = [&](int, const regrasp::planner::CfNode&) {
    const auto now = std::chrono::steady_clock::now();
    if (interrupted || now < next_check) return;
    next_check = now + std::chrono::milliseconds(100);
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) {
      interrupted = true;  // the exception stays set until the search has ended
      cancel = true;
    }
  };
  PyPlan out;
  out.num_joints = s.num_joints();
  {
    py::gil_scoped_release release;
    try {
      out.plan = regrasp::planner::PlanScene(s.scene, options);
    } catch (...) {
      if (interrupted) {
        py::gil_scoped_acquire gil;
        PyErr_Clear();
      }
      throw;
    }
  }
  if (interrupted) throw py::error_already_set();
  return out;
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "The regrasp engine (see the package regrasp and docs/python.md).";
  m.attr("__version__") = std::string(regrasp::base::EngineVersion());
  // Tried before pybind11's own translations (InputError is a std::runtime_error).
  py::register_exception<regrasp::base::InputError>(m, "InputError", PyExc_ValueError)
      .attr("__doc__") = "Bad input (a scene, an option): the message the command line prints.";
  py::register_exception<regrasp::base::InternalError>(m, "InternalError", PyExc_RuntimeError)
      .attr("__doc__") = "A bug in regrasp: an invariant that must hold did not.";

  py::class_<PyScene>(m, "Scene", "A validated scene (docs/formats.md §1).")
      .def_property_readonly(
          "name", [](const PyScene& s) { return s.scene.name; }, "The scene's `name`.")
      .def_property_readonly(
          "description", [](const PyScene& s) { return s.scene.description; },
          "The scene's `description`.")
      .def_property_readonly(
          "source", [](const PyScene& s) { return s.source; },
          "The file path or name that messages about this scene use.")
      .def_property_readonly("num_joints", &PyScene::num_joints, "Joints of the hand.")
      .def_property_readonly("planner", &PyScene::PlannerDict,
                             "The `planner:` values, in the scene file's keys and units.")
      .def(
          "yaml", [](const PyScene& s) { return regrasp::formats::SceneYaml(s.scene); },
          "The complete scene file text (formats::SceneYaml).")
      .def("_with_planner", &PyScene::WithPlanner, py::arg("overrides"),
           "regrasp.plan's keyword options (tools/python/regrasp/__init__.py).")
      .def("__repr__", [](const PyScene& s) {
        return "<regrasp.Scene " + s.scene.name + " from " + s.source + ">";
      });

  py::class_<PyPlan>(m, "Plan", "The result of regrasp.plan (docs/formats.md §3).")
      .def_property_readonly(
          "scene", [](const PyPlan& p) { return p.plan.scene; }, "The scene's name.")
      .def_property_readonly(
          "status",
          [](const PyPlan& p) { return std::string(regrasp::planner::ToString(p.plan.status)); },
          "'found', 'exhausted' or 'budget' ('cancelled' is never returned).")
      .def_property_readonly(
          "message", [](const PyPlan& p) { return p.plan.message; },
          "Why the search ended, one line.")
      .def_property_readonly("stats", &PyPlan::Stats, "plan.json's `stats`, as a dict.")
      .def_property_readonly("path", &PyPlan::Path,
                             "plan.json's `path`: dicts with tree, node, cf, grasp.")
      .def_property_readonly("t_s", &PyPlan::Times, "Sample times, seconds, shape (N,).")
      .def_property_readonly("joints_rad", &PyPlan::Joints,
                             "Joint angles per sample, radians, shape (N, joints).")
      .def_property_readonly("object_pose", &PyPlan::ObjectPoses,
                             "Object pose per sample in the world: x, y, theta_rad (wrapped to "
                             "(-pi, pi]), shape (N, 3).")
      .def(
          "plan_json", [](const PyPlan& p) { return regrasp::formats::PlanJson(p.plan); },
          "The regrasp.plan/1 text `regrasp plan` writes to plan.json.")
      .def(
          "trajectory_csv",
          [](const PyPlan& p) {
            return regrasp::formats::TrajectoryCsv(p.plan, static_cast<std::size_t>(p.num_joints));
          },
          "The text `regrasp plan` writes to trajectory.csv.")
      .def("__repr__", [](const PyPlan& p) {
        return "<regrasp.Plan " + p.plan.scene + ": " +
               std::string(regrasp::planner::ToString(p.plan.status)) + ">";
      });

  m.def("load_scene", &LoadScene, py::arg("path"));
  m.def("scene_from_yaml", &SceneFromYaml, py::arg("text"), py::arg("name"));
  m.def("inspect_json", &InspectJson, py::arg("scene"));
  m.def("step_json", &StepJson, py::arg("scene"), py::arg("joints_deg"), py::arg("grasp"),
        py::arg("increment_deg"));
  m.def("plan", &Plan, py::arg("scene"));
}
