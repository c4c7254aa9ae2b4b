// regrasp inspect | step | plan | replay | serve | request: the single-scene commands
// (docs/formats.md §2-5, §8).
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "../common/stop_signals.h"
#include "commands.h"
#include "regrasp/app/daemon.h"
#include "regrasp/app/plan_directory.h"
#include "regrasp/base/check.h"
#include "regrasp/base/number_text.h"
#include "regrasp/bus/bus.h"
#include "regrasp/bus/lcm_codec.h"
#include "regrasp/bus/plan_messages.h"
#include "regrasp/bus/wire_check.h"
#include "regrasp/formats/plan_file.h"
#include "regrasp/formats/report.h"
#include "regrasp/formats/scene_file.h"
#include "regrasp/formats/scene_writer.h"
#include "regrasp/geometry/hand.h"
#include "regrasp/geometry/pose2.h"
#include "regrasp/plan_request_t.hpp"
#include "regrasp/plan_status_t.hpp"
#include "regrasp/planner/inspect.h"
#include "regrasp/planner/planner.h"
#include "regrasp/planner/replay.h"

namespace {

using regrasp::cli::kExitInputError;
using regrasp::cli::kExitStopped;

int RunInspect(const std::string& scene_path, bool json) {
  const regrasp::planner::Scene scene = regrasp::formats::LoadSceneFile(scene_path);
  regrasp::planner::InspectReport report;
  try {
    report = regrasp::planner::InspectScene(scene);
  } catch (const regrasp::base::InputError& e) {
    throw regrasp::base::InputError(scene_path + ": " + e.what());
  }
  std::cout << (json ? regrasp::formats::InspectJson(report)
                     : regrasp::formats::InspectText(report));
  return 0;
}

int RunStep(const std::string& scene_path, const std::string& from,
            const std::vector<double>& joints_deg, double increment_deg, bool json) {
  const regrasp::planner::Scene scene = regrasp::formats::LoadSceneFile(scene_path);
  std::vector<double> target;
  for (double d : joints_deg) target.push_back(regrasp::geometry::DegToRad(d));
  // The joints depend on the scene's hand: checked here, where the flag is known.
  if (const std::string problem =
          regrasp::planner::StepTargetProblem(regrasp::geometry::Hand(scene.hand), target);
      !problem.empty())
    throw regrasp::base::InputError("--joints-deg: " + problem);
  const std::optional<regrasp::planner::SceneEnd> end = regrasp::planner::ParseSceneEnd(from);
  REGRASP_DEMAND(end.has_value());  // --grasp is checked against the two names
  const regrasp::planner::StepReport report =
      regrasp::planner::StepScene(scene, *end, target, regrasp::geometry::DegToRad(increment_deg));
  std::cout << (json ? regrasp::formats::StepJson(report) : regrasp::formats::StepText(report));
  return report.outcome == regrasp::mechanics::MotionOutcome::kReached ? 0 : kExitStopped;
}

int RunPlan(const std::string& scene_path, const std::string& out_dir, const std::string& lcm_url,
            const std::string& channel_suffix, const std::string& method,
            const regrasp::cli::PlannerFlags& flags, bool json) {
  // The planner options are checked before the scene, like every other option.
  const std::optional<regrasp::planner::PlannerMethod> method_override =
      regrasp::cli::MethodOption(method);
  (void)regrasp::cli::CheckPlannerFlags(flags);
  regrasp::planner::Scene scene = regrasp::formats::LoadSceneFile(scene_path);
  if (method_override) scene.planner.method = *method_override;
  regrasp::cli::PlannerSettings settings = regrasp::cli::ApplyPlannerFlags(scene.planner, flags);
  scene.planner = settings.options;
  // Refuse an unusable --out before spending the planning time.
  if (const std::string problem = regrasp::app::CreateOutputDirectory(out_dir); !problem.empty())
    throw regrasp::base::InputError("--out " + out_dir + ": " + problem);
  const regrasp::app::PlannedScene planned = regrasp::app::PlanIntoDirectory(
      scene, out_dir, lcm_url, regrasp::bus::Channels{channel_suffix},
      {settings.use_time_limit, std::move(settings.overrides)});
  const regrasp::planner::Plan& plan = planned.plan;
  if (json) {
    std::cout << regrasp::formats::PlanSummaryJson(plan);
  } else {
    std::cout << "scene " << plan.scene << ": " << plan.message << "\n"
              << "nodes " << plan.stats.nodes_start_tree << " (start tree) + "
              << plan.stats.nodes_goal_tree << " (goal tree), " << plan.stats.steps << " steps, "
              << plan.stats.wall_time_s << " s (method " << plan.stats.method << ")\n";
    if (plan.status == regrasp::planner::PlanStatus::kFound)
      std::cout << plan.stats.cf_transitions << " CF transitions, " << plan.trajectory.size()
                << " samples, joint path " << regrasp::geometry::RadToDeg(plan.stats.joint_path_rad)
                << " deg\n";
    std::cout << "wrote " << out_dir << "/plan.json, " << out_dir << "/trajectory.csv and "
              << out_dir << "/plan.lcmlog (" << planned.nodes_published << " nodes)\n";
  }
  return plan.status == regrasp::planner::PlanStatus::kFound ? 0 : kExitStopped;
}

// Replays PLAN.json's trajectory in SCENE (planner::ReplayPlan): exit 0 when every sample
// reproduces (or there is nothing to replay), 3 when it diverges or stalls.
int RunReplay(const std::string& scene_path, const std::string& plan_path, int subdivisions,
              bool json) {
  const regrasp::planner::Scene scene = regrasp::formats::LoadSceneFile(scene_path);
  // Refuses a plan for another scene (by name) or another hand (joint count).
  const regrasp::planner::Plan plan = regrasp::formats::ReadPlanFile(plan_path, scene);
  regrasp::planner::ReplayOptions options;
  options.subdivisions = subdivisions;
  const regrasp::planner::ReplayResult result = regrasp::planner::ReplayPlan(scene, plan, options);
  std::cout << (json ? regrasp::formats::ReplayJson(plan, result)
                     : regrasp::formats::ReplayText(plan, result));
  return result.status == regrasp::planner::ReplayStatus::kReplays ? 0 : kExitStopped;
}

int RunServe(const std::string& lcm_url, const std::string& channel_suffix, int workers,
             const std::string& ready_file) {
  const auto bus = regrasp::bus::OpenLcmBus(lcm_url);
  regrasp::app::DaemonOptions options;
  options.channels.suffix = channel_suffix;
  options.workers = workers;
  regrasp::cli::InstallStopSignals({SIGTERM, SIGINT});
  regrasp::app::PlanDaemon daemon(*bus, options);
  // A bus that refuses the first heartbeat (a read-only log, say) is reported before anything
  // says the daemon is listening: one line, exit 2.
  if (daemon.Heartbeat()) {
    if (!ready_file.empty()) std::ofstream(ready_file) << "ready\n";
    std::cerr << "regrasp serve: listening on " << options.channels.PlanRequest() << " with "
              << workers << " worker(s)\n";
    (void)daemon.Run(regrasp::cli::StopRequested());
  }
  daemon.Shutdown();  // final statuses, as far as the bus still takes them
  if (const std::string fatal = daemon.fatal_error(); !fatal.empty())
    throw regrasp::bus::BusError("serve: " + fatal);
  const auto c = daemon.counters();
  std::cerr << "regrasp serve: stopped; " << c.received << " requests, " << c.finished
            << " planned, " << c.rejected << " refused, " << c.undecodable
            << " undecodable messages\n";
  return 0;
}

int RunRequest(const std::string& scene_path, const std::string& lcm_url,
               const std::string& channel_suffix, double timeout_s, std::string request_id,
               const std::string& out_dir, const std::string& method,
               const regrasp::cli::PlannerFlags& flags, bool json) {
  const std::optional<regrasp::planner::PlannerMethod> method_override =
      regrasp::cli::MethodOption(method);
  (void)regrasp::cli::CheckPlannerFlags(flags);
  // The daemon plans every request under a wall-clock budget: plan_request_t has no way to say
  // otherwise.
  if (flags.time_limit == "none")
    throw regrasp::base::InputError(
        "--time-limit none: not available for request (the daemon always plans under a "
        "wall-clock budget; give seconds, at most 1e6)");
  // Validate locally first: a bad scene is reported here, with its file and line.
  regrasp::planner::Scene scene = regrasp::formats::LoadSceneFile(scene_path);
  std::ifstream in(scene_path);
  std::stringstream text;
  text << in.rdbuf();
  std::string scene_yaml = text.str();
  if (method_override) scene.planner.method = *method_override;
  const regrasp::cli::PlannerSettings settings =
      regrasp::cli::ApplyPlannerFlags(scene.planner, flags);
  // max_nodes and time_limit_s travel as the request's own overrides; the other settings in
  // the scene sent, written back with them (unchanged bytes when there are none).
  regrasp::cli::PlannerFlags in_scene = flags;
  in_scene.max_nodes.clear();
  in_scene.time_limit.clear();
  if (method_override || !in_scene.empty()) {
    regrasp::planner::Scene sent = scene;
    sent.planner = regrasp::cli::ApplyPlannerFlags(scene.planner, in_scene).options;
    scene_yaml = regrasp::formats::SceneYaml(sent);
  }
  scene.planner = settings.options;
  // Refuse an unusable --out before asking for a plan.
  if (!out_dir.empty()) {
    if (const std::string problem = regrasp::app::CreateOutputDirectory(out_dir); !problem.empty())
      throw regrasp::base::InputError("--out " + out_dir + ": " + problem);
  }
  if (request_id.empty()) request_id = scene.name + "-" + std::to_string(::getpid());
  const auto bus = regrasp::bus::OpenLcmBus(lcm_url);
  const regrasp::bus::Channels channels{channel_suffix};
  std::optional<::regrasp::plan_status_t> final_status;
  // Statuses for our id: LCM delivers them in Handle, on this thread, so all come after our
  // publish, as RequestFollower wants.
  regrasp::bus::RequestFollower follower;
  int nodes = 0;
  // With --out, the plan is rebuilt from the broadcast as regrasp-logger rebuilds it.
  regrasp::bus::PlanAssembler assembler(channels);
  const bool assemble = !out_dir.empty();
  // Other requests' messages are dropped as they come: only ours is kept.
  auto take = [&](const regrasp::bus::BusMessage& m) {
    if (!assembler.Add(m)) return;
    if (const std::string other = assembler.last_request_id(); other != request_id)
      assembler.Forget(other);
  };
  std::string handler_failure;  // an exception in the handler (a bug): ends the wait, exit 2
  // Handlers run under LCM's C dispatch: nothing may escape; the first failure is kept.
  auto guarded = [&handler_failure](auto&& body) noexcept {
    try {
      body();
    } catch (const std::exception& e) {
      if (handler_failure.empty()) handler_failure = e.what();
    } catch (...) {
      if (handler_failure.empty()) handler_failure = "unknown exception";
    }
  };
  bus->Subscribe(channels.PlanStatus(), [&](const regrasp::bus::BusMessage& m) {
    guarded([&] {
      ::regrasp::plan_status_t st{};
      if (!regrasp::bus::DecodeChecked(m.bytes, &st)) return;  // not ours to answer
      const std::optional<regrasp::bus::RequestState> state =
          regrasp::bus::RequestStateOf(st.state);
      if (st.request_id != request_id || !state) return;
      if (assemble && !final_status) take(m);
      if (follower.Add(*state) && !final_status) final_status = st;
    });
  });
  bus->Subscribe(
      channels.PlanNode(),
      [&](const regrasp::bus::BusMessage& m) {
        ++nodes;
        if (assemble) guarded([&] { take(m); });
      },
      100000);
  if (assemble) {
    bus->Subscribe(channels.PlanTrajectory(),
                   [&](const regrasp::bus::BusMessage& m) { guarded([&] { take(m); }); });
  }
  ::regrasp::plan_request_t req{};
  req.utime = regrasp::bus::NowUtime();
  req.request_id = request_id;
  req.scene_yaml = scene_yaml;
  req.max_nodes = flags.max_nodes.empty() ? 0 : settings.options.max_nodes;
  req.time_limit_s = flags.time_limit.empty() ? 0 : settings.options.time_limit_s;
  bus->Publish(channels.PlanRequest(), regrasp::bus::EncodeLcm(req), req.utime);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!final_status && handler_failure.empty() && std::chrono::steady_clock::now() < deadline)
    bus->Handle(100);
  if (!handler_failure.empty())
    throw regrasp::base::InternalError("internal error (a bug in regrasp): request " + request_id +
                                       ": handling a status: " + handler_failure);
  if (!final_status)
    throw regrasp::base::InputError("request " + request_id + ": no answer from a daemon on " +
                                    channels.PlanRequest() + " within " +
                                    std::to_string(timeout_s) + " s");
  const auto& st = *final_status;
  const std::optional<regrasp::bus::RequestState> known = regrasp::bus::RequestStateOf(st.state);
  const std::string state = known ? std::string(regrasp::bus::ToString(*known)) : "unknown";
  if (json) {
    std::cout << regrasp::formats::RequestSummaryJson(
        {request_id, state, st.nodes_start_tree, st.nodes_goal_tree, st.cf_transitions, nodes});
  } else {
    std::cout << "request " << request_id << ": "
              << regrasp::cli::StateAndMessage(state, st.message) << "\n";
  }
  if (assemble) {
    if (std::optional<regrasp::planner::Plan> plan = assembler.AssembledPlan(request_id)) {
      // What `regrasp plan` records and the messages do not carry.
      plan->scene = scene.name;
      plan->stats.method = std::string(regrasp::planner::ToString(scene.planner.method));
      plan->stats.overrides = settings.overrides;
      regrasp::formats::WritePlanFiles(*plan, out_dir, regrasp::app::JointCount(scene));
      if (!json)
        std::cout << "wrote " << out_dir << "/plan.json and " << out_dir << "/trajectory.csv\n";
    } else if (st.state == ::regrasp::plan_status_t::STATE_FOUND) {
      throw regrasp::base::InputError("request " + request_id +
                                      ": found, but its trajectory never arrived; --out " +
                                      out_dir + " not written");
    }
  }
  if (st.state == ::regrasp::plan_status_t::STATE_REFUSED_DUPLICATE) {
    std::cerr << "regrasp: error: request " << request_id
              << ": refused: a request with this id is already queued or running (choose "
                 "another --request-id)\n";
    return kExitInputError;
  }
  if (st.state == ::regrasp::plan_status_t::STATE_ERROR) {
    std::cerr << "regrasp: error: request " << request_id << ": " << st.message << "\n";
    return kExitInputError;
  }
  return st.state == ::regrasp::plan_status_t::STATE_FOUND ? 0 : kExitStopped;
}

}  // namespace

namespace regrasp::cli {

void AddPlanCommands(CLI::App& app, Commands& out) {
  struct Options {
    std::string scene_path;
    bool json = false;
    std::string from = "start";
    std::vector<double> joints_deg;
    double increment_deg = 0.1;
    std::string out_dir;
    std::string lcm_url;
    std::string channel_suffix;
    int workers = 1;
    std::string ready_file;
    double timeout_s = 600;
    std::string request_id;
    std::string plan_path;
    int subdivisions = 10;
    std::string method;
    regrasp::cli::PlannerFlags planner;
  };
  auto o = std::make_shared<Options>();
  auto& scene_path = o->scene_path;
  auto& json = o->json;
  CLI::App* inspect = app.add_subcommand(
      "inspect", "Build the start and goal grasps and report joints, object pose, contacts, CF");
  inspect->add_option("SCENE", scene_path, "Scene file (YAML, format regrasp.scene/1)")->required();
  inspect->add_flag("--json", json, "Print one regrasp.inspect/1 JSON object");

  auto& from = o->from;
  auto& joints_deg = o->joints_deg;
  auto& increment_deg = o->increment_deg;
  CLI::App* step = app.add_subcommand(
      "step",
      "Move the fingers quasi-statically from a grasp to given joint angles; exit 0 when "
      "reached, 3 when the motion stopped (lost stability, inadmissible, pose failure)");
  step->add_option("SCENE", scene_path, "Scene file (YAML, format regrasp.scene/1)")->required();
  step->add_option("--grasp", from, "Grasp to start from: start or goal")
      ->capture_default_str()
      ->check(CLI::IsMember({"start", "goal"}));
  step->add_option("--joints-deg", joints_deg,
                   "Target angle of every joint, degrees (A B ... or A,B,...)")
      ->required()
      ->expected(1, 64)
      ->delimiter(',');
  step->add_option("--increment-deg", increment_deg, "Largest joint increment per step, degrees")
      ->capture_default_str()
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            const std::string max =
                regrasp::base::FormatNumber(regrasp::planner::kMaxStepIncrementDeg);
            double v = 0.0;
            try {
              v = std::stod(text);
            } catch (const std::exception&) {
              return "expected a number, got " + text;
            }
            return v > 0.0 && v <= regrasp::planner::kMaxStepIncrementDeg
                       ? ""
                       : "must be > 0 and <= " + max + ", got " + text;
          },
          "(0, " + regrasp::base::FormatNumber(regrasp::planner::kMaxStepIncrementDeg) + "]"));
  step->add_flag("--json", json, "Print one regrasp.step/1 JSON object");

  auto& out_dir = o->out_dir;
  CLI::App* plan = app.add_subcommand(
      "plan",
      "Plan the reconfiguration from the start grasp to the goal grasp; writes "
      "OUT/plan.json and OUT/trajectory.csv; exit 0 found, 3 no plan (exhausted or budget)");
  plan->add_option("SCENE", scene_path, "Scene file (YAML, format regrasp.scene/1)")->required();
  plan->add_option("--out", out_dir, "Output directory (created if missing)")->required();
  plan->add_flag("--json", json, "Also print a summary JSON object on stdout");
  plan->add_option("--method", o->method,
                   "Planner method, thesis or contact (overrides the scene's planner.method)");
  auto& lcm_url = o->lcm_url;
  auto& channel_suffix = o->channel_suffix;
  plan->add_option("--lcm-url", lcm_url,
                   "Also publish nodes, trajectory and status on this LCM URL");
  plan->add_option("--channel-suffix", channel_suffix, "Append _SUFFIX to every channel name");
  regrasp::cli::AddPlannerFlags(plan, o->planner);

  auto& plan_path = o->plan_path;
  auto& subdivisions = o->subdivisions;
  CLI::App* replay = app.add_subcommand(
      "replay",
      "Replay a plan's trajectory quasi-statically and check that every sample reproduces "
      "(pose, contacts, grasp condition); exit 0 replays, 3 diverges or stalls");
  replay
      ->add_option("SCENE", scene_path, "Scene file the plan is for (YAML, format regrasp.scene/1)")
      ->required();
  replay->add_option("PLAN", plan_path, "Plan file (plan.json, format regrasp.plan/1)")->required();
  replay
      ->add_option("--subdivisions", subdivisions,
                   "Quasi-static increments per trajectory interval (1..1000)")
      ->capture_default_str()
      ->check(regrasp::cli::IntegerRange(1, 1000));
  replay->add_flag("--json", json, "Print one regrasp.replay/1 JSON object");

  auto& workers = o->workers;
  auto& ready_file = o->ready_file;
  CLI::App* serve = app.add_subcommand(
      "serve",
      "The headless daemon: plans requests from LCM, publishes nodes, trajectories, status and "
      "a heartbeat; runs until SIGTERM/SIGINT");
  serve->add_option("--lcm-url", lcm_url, "LCM URL (default: LCM_DEFAULT_URL, else LCM's default)");
  serve->add_option("--channel-suffix", channel_suffix, "Append _SUFFIX to every channel name");
  serve->add_option("--workers", workers, "Concurrent jobs")
      ->capture_default_str()
      ->check(regrasp::cli::IntegerRange(1, 64));
  serve->add_option("--ready-file", ready_file,
                    "Create this file once subscribed (for supervisors and tests)");
  auto& timeout_s = o->timeout_s;
  auto& request_id = o->request_id;
  CLI::App* request = app.add_subcommand(
      "request",
      "Send one plan request to a running daemon and wait for its result (exit codes as plan)");
  request->add_option("SCENE", scene_path, "Scene file (YAML, format regrasp.scene/1)")->required();
  request->add_option("--lcm-url", lcm_url,
                      "LCM URL (default: LCM_DEFAULT_URL, else LCM's default)");
  request->add_option("--channel-suffix", channel_suffix, "Append _SUFFIX to every channel name");
  request->add_option("--timeout", timeout_s, "Seconds to wait for the final status")
      ->capture_default_str();
  request->add_option("--request-id", request_id,
                      "Request id (default: scene name and process id)");
  request->add_option("--out", out_dir,
                      "Also write DIR/plan.json and DIR/trajectory.csv, as regrasp plan does, "
                      "from what the daemon sends (created if missing)");
  request->add_option("--method", o->method,
                      "Planner method, thesis or contact (overrides the scene's planner.method)");
  regrasp::cli::AddPlannerFlags(request, o->planner);
  request->add_flag("--json", json, "Print a summary JSON object");

  out.push_back({inspect, [o] { return RunInspect(o->scene_path, o->json); }});
  out.push_back({step, [o] {
                   return RunStep(o->scene_path, o->from, o->joints_deg, o->increment_deg, o->json);
                 }});
  out.push_back({plan, [o] {
                   return RunPlan(o->scene_path, o->out_dir, o->lcm_url, o->channel_suffix,
                                  o->method, o->planner, o->json);
                 }});
  out.push_back(
      {replay, [o] { return RunReplay(o->scene_path, o->plan_path, o->subdivisions, o->json); }});
  out.push_back(
      {serve, [o] { return RunServe(o->lcm_url, o->channel_suffix, o->workers, o->ready_file); }});
  out.push_back({request, [o] {
                   return RunRequest(o->scene_path, o->lcm_url, o->channel_suffix, o->timeout_s,
                                     o->request_id, o->out_dir, o->method, o->planner, o->json);
                 }});
}

}  // namespace regrasp::cli
