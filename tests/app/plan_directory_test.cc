// Tests for regrasp/app/plan_directory.h: the output directory made (or refused), and one scene
// planned into it: the three files, read back independently (plan.json by the plan reader,
// trajectory.csv against the CSV writer, plan.lcmlog by LCM's own log reader).
#include "regrasp/app/plan_directory.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "app/app_test_files.h"
#include "regrasp/base/check.h"
#include "regrasp/formats/plan_file.h"
#include "regrasp/formats/scene_file.h"
#include "regrasp/formats/scene_writer.h"
#include "regrasp/plan_request_t.hpp"

namespace regrasp::app {
namespace {

namespace fs = std::filesystem;
using testing::Read;
using testing::TempDir;

// Missing directories are made, parents included; an existing one is fine; a file is refused.
TEST(CreateOutputDirectoryTest, MakesOrRefuses) {
  TempDir tmp;
  const fs::path nested = tmp.path() / "a" / "b" / "c";
  EXPECT_EQ(CreateOutputDirectory(nested), "");
  EXPECT_TRUE(fs::is_directory(nested));
  EXPECT_EQ(CreateOutputDirectory(nested), "");
  std::ofstream(tmp.path() / "file") << "x";
  EXPECT_EQ(CreateOutputDirectory(tmp.path() / "file"), "exists and is not a directory");
  const std::string below_a_file = CreateOutputDirectory(tmp.path() / "file" / "sub");
  EXPECT_EQ(below_a_file.rfind("cannot create directory: ", 0), 0u) << below_a_file;
}

// A symlink in place of the directory is refused, even one to a directory, which stays empty.
TEST(CreateOutputDirectoryTest, RefusesASymlinkedDirectory) {
  TempDir tmp;
  fs::create_directory(tmp.path() / "elsewhere");
  fs::create_directory_symlink("elsewhere", tmp.path() / "out");
  EXPECT_EQ(CreateOutputDirectory(tmp.path() / "out"),
            "is a symbolic link; refusing to write through it");
  EXPECT_THROW(
      (void)PlanIntoDirectory(formats::LoadSceneFile(testing::ShippedScene("triangle.yaml")),
                              tmp.path() / "out"),
      base::InputError);
  EXPECT_TRUE(fs::is_empty(tmp.path() / "elsewhere"));
}

// The triangle (an exhausted search of 5 + 5 nodes) into a directory: plan.json reads back as
// the returned plan, trajectory.csv is its CSV with the hand's joint columns, and the log holds
// one node message per node of the two trees and then the status, on the channels asked for.
TEST(PlanIntoDirectoryTest, WritesThePlansThreeFiles) {
  TempDir tmp;
  const planner::Scene scene = formats::LoadSceneFile(testing::ShippedScene("triangle.yaml"));
  std::ofstream(tmp.path() / "other.txt") << "mine";
  const PlannedScene planned = PlanIntoDirectory(scene, tmp.path(), "", bus::Channels{"T"});
  const planner::Plan& plan = planned.plan;
  EXPECT_EQ(plan.scene, scene.name);
  EXPECT_EQ(plan.status, planner::PlanStatus::kExhausted);

  const planner::Plan back = formats::ReadPlanFile(tmp.path() / "plan.json", scene);
  EXPECT_EQ(back.status, plan.status);
  EXPECT_EQ(back.message, plan.message);
  EXPECT_EQ(back.stats.nodes_start_tree, plan.stats.nodes_start_tree);
  EXPECT_EQ(back.stats.nodes_goal_tree, plan.stats.nodes_goal_tree);
  EXPECT_EQ(back.stats.steps, plan.stats.steps);
  EXPECT_EQ(back.stats.method, "contact");
  // No samples, but the hand's two joint columns: the same columns whatever the status.
  EXPECT_EQ(Read(tmp.path() / "trajectory.csv"), formats::TrajectoryCsv(plan, JointCount(scene)));
  EXPECT_EQ(Read(tmp.path() / "trajectory.csv"), "t,q0_rad,q1_rad,x,y,theta_rad\n");
  EXPECT_EQ(Read(tmp.path() / "other.txt"), "mine");

  lcm::LogFile log((tmp.path() / "plan.lcmlog").string(), "r");
  ASSERT_TRUE(log.good());
  std::map<std::string, int> events;
  std::string last;
  for (const lcm::LogEvent* e = log.readNextEvent(); e; e = log.readNextEvent()) {
    ++events[e->channel];
    last = e->channel;
  }
  const int nodes = plan.stats.nodes_start_tree + plan.stats.nodes_goal_tree;
  EXPECT_EQ(planned.nodes_published, nodes);
  EXPECT_EQ(events["REGRASP_PLAN_NODE_T"], nodes);
  EXPECT_EQ(events.count("REGRASP_PLAN_TRAJECTORY_T"), 0u);  // nothing found
  EXPECT_EQ(last, "REGRASP_PLAN_STATUS_T");
  EXPECT_EQ(events["REGRASP_PLAN_REQUEST_T"], 1);
}

// The log starts with the request for the scene as planned: request id the scene's name, its
// scene_yaml the scene writer's text, which loads back to the same scene.
TEST(PlanIntoDirectoryTest, TheLogStartsWithTheScenesRequest) {
  TempDir tmp;
  planner::Scene scene = formats::LoadSceneFile(testing::ShippedScene("triangle.yaml"));
  scene.planner.method = planner::PlannerMethod::kThesis;  // as `regrasp plan --method thesis`
  (void)PlanIntoDirectory(scene, tmp.path());
  lcm::LogFile log((tmp.path() / "plan.lcmlog").string(), "r");
  ASSERT_TRUE(log.good());
  const lcm::LogEvent* first = log.readNextEvent();
  ASSERT_NE(first, nullptr);
  EXPECT_EQ(first->channel, "REGRASP_PLAN_REQUEST");
  ::regrasp::plan_request_t request{};
  ASSERT_EQ(request.decode(first->data, 0, first->datalen), first->datalen);
  EXPECT_EQ(request.request_id, scene.name);
  EXPECT_EQ(request.scene_yaml, formats::SceneYaml(scene));
  EXPECT_EQ(request.max_nodes, 0);
  EXPECT_EQ(request.time_limit_s, 0.0);
  EXPECT_EQ(formats::ParseScene(request.scene_yaml, "request").planner.method,
            planner::PlannerMethod::kThesis);
  int requests = 1;
  for (const lcm::LogEvent* e = log.readNextEvent(); e; e = log.readNextEvent())
    requests += e->channel == "REGRASP_PLAN_REQUEST" ? 1 : 0;
  EXPECT_EQ(requests, 1);
}

// A found plan (the heptagon slide) also broadcasts its trajectory; its plan.json holds it.
TEST(PlanIntoDirectoryTest, AFoundPlanBroadcastsItsTrajectory) {
  TempDir tmp;
  const planner::Scene scene = formats::LoadSceneFile(testing::ShippedScene("heptagon-slide.yaml"));
  const PlannedScene planned = PlanIntoDirectory(scene, tmp.path());
  ASSERT_EQ(planned.plan.status, planner::PlanStatus::kFound);
  EXPECT_EQ(formats::ReadPlanFile(tmp.path() / "plan.json", scene).trajectory.size(),
            planned.plan.trajectory.size());
  lcm::LogFile log((tmp.path() / "plan.lcmlog").string(), "r");
  int trajectories = 0;
  for (const lcm::LogEvent* e = log.readNextEvent(); e; e = log.readNextEvent())
    trajectories += e->channel == "REGRASP_PLAN_TRAJECTORY" ? 1 : 0;
  EXPECT_EQ(trajectories, 1);
}

// A symlink in place of any of the three files is refused before planning, naming it; the file
// it points at keeps its bytes and nothing is written.
TEST(PlanIntoDirectoryTest, RefusesASymlinkedOutputFile) {
  const planner::Scene scene = formats::LoadSceneFile(testing::ShippedScene("triangle.yaml"));
  for (const char* name : {"plan.lcmlog", "plan.json", "trajectory.csv"}) {
    TempDir tmp;
    fs::create_directory(tmp.path() / "out");
    std::ofstream(tmp.path() / "precious") << "not a plan";
    fs::create_symlink("../precious", tmp.path() / "out" / name);
    try {
      (void)PlanIntoDirectory(scene, tmp.path() / "out");
      ADD_FAILURE() << name << ": no error";
    } catch (const base::InputError& e) {
      EXPECT_EQ(std::string(e.what()), (tmp.path() / "out" / name).string() +
                                           ": is a symbolic link; refusing to write through it");
    }
    EXPECT_EQ(Read(tmp.path() / "precious"), "not a plan") << name;
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(tmp.path() / "out"))
      names.push_back(e.path().filename().string());
    EXPECT_EQ(names, std::vector<std::string>{name});
  }
}

// The temporaries a killed writer left in DIR are removed; a running process's stay.
TEST(PlanIntoDirectoryTest, RemovesStaleTemporaries) {
  TempDir tmp;
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) ::_exit(0);
  ASSERT_EQ(::waitpid(child, nullptr, 0), child);  // reaped: a pid of no process
  const std::string stale = ".plan.json.tmp." + std::to_string(child) + ".0";
  const std::string live = ".plan.json.tmp." + std::to_string(::getppid()) + ".0";
  std::ofstream(tmp.path() / stale) << "{";
  std::ofstream(tmp.path() / live) << "{";
  (void)PlanIntoDirectory(formats::LoadSceneFile(testing::ShippedScene("triangle.yaml")),
                          tmp.path());
  EXPECT_FALSE(fs::exists(tmp.path() / stale));
  EXPECT_TRUE(fs::exists(tmp.path() / live));
  EXPECT_TRUE(fs::exists(tmp.path() / "plan.json"));
}

// A directory that does not exist is bad input naming the file that cannot be written.
TEST(PlanIntoDirectoryTest, AMissingDirectoryIsBadInput) {
  TempDir tmp;
  EXPECT_THROW(
      (void)PlanIntoDirectory(formats::LoadSceneFile(testing::ShippedScene("triangle.yaml")),
                              tmp.path() / "missing"),
      base::InputError);
}

}  // namespace
}  // namespace regrasp::app
