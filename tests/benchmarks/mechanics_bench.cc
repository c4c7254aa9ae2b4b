// Benchmarks of the mechanics the planner runs at every step: the object motion LP (both
// backends), grasp classification, minimum-norm forces, and the two pose solvers, all on the
// thesis hand holding the regular heptagon of scenes/heptagon.yaml.
#include <benchmark/benchmark.h>

#include <cmath>

#include "regrasp/contact/contact_finder.h"
#include "regrasp/mechanics/contact_forces.h"
#include "regrasp/mechanics/grasp.h"
#include "regrasp/mechanics/grasp_condition.h"
#include "regrasp/mechanics/object_motion.h"
#include "regrasp/mechanics/pose_solve.h"
#include "regrasp/mechanics/quasi_static.h"
#include "regrasp/mechanics/wrench.h"

namespace regrasp::mechanics {
namespace {

struct Setup {
  geometry::Hand hand{geometry::ThesisHand()};
  geometry::ConvexPolygon object{[] {
    std::vector<geometry::Vec2> v;
    for (int k = 0; k < 7; ++k)
      v.push_back(
          {22 * std::cos(2 * geometry::kPi * k / 7), 22 * std::sin(2 * geometry::kPi * k / 7)});
    return v;
  }()};
  contact::ContactFinder finder{object, hand.polygons(), contact::ContactOptions{0.05}};
  HandObjectState state;
  std::vector<contact::Contact> contacts;
  Eigen::Matrix3Xd W;
  Eigen::VectorXd normal_velocity;  // the right finger opening by 0.1 deg, the left pushing
  Setup() {
    state = PlaceGrasp(hand, object, GraspDef{1, 0.0}, 0.05).state;
    contacts = finder.Find(state.X_WO, hand.PolygonPoses(state.joints_rad));
    W = WrenchMatrix(contacts, state.X_WO.translation());
    Eigen::VectorXd dq(2);
    dq << -geometry::DegToRad(0.1), -geometry::DegToRad(0.05);
    normal_velocity = NormalJacobian(hand, state.joints_rad, contacts) * dq;
  }
  // The pose problem of that increment with the LP's maintained contacts.
  PoseProblem Problem() const {
    const ObjectMotion m = SolveObjectMotion(W, {0, -1}, normal_velocity, LpBackend::kClp, 22.0);
    PoseProblem p;
    p.hand = &hand;
    p.object = &object;
    p.joints_rad = {state.joints_rad[0] - geometry::DegToRad(0.1),
                    state.joints_rad[1] - geometry::DegToRad(0.05)};
    p.X_WO_guess = state.X_WO;
    for (int i : m.maintained) p.maintained.push_back(contacts[i]);
    p.search_radius = 0.5;
    return p;
  }
};

const Setup& S() {
  static const Setup setup;
  return setup;
}

void BM_ObjectMotionLp(benchmark::State& st) {
  const auto backend = static_cast<LpBackend>(st.range(0));
  for (auto _ : st)
    benchmark::DoNotOptimize(SolveObjectMotion(S().W, {0, -1}, S().normal_velocity, backend, 22.0));
  st.SetLabel(std::string(ToString(backend)) + ", 4 contacts");
}
BENCHMARK(BM_ObjectMotionLp)
    ->Arg(static_cast<int>(LpBackend::kClp))
    ->Arg(static_cast<int>(LpBackend::kEnumeration));

void BM_SingleLp(benchmark::State& st) {
  const auto backend = static_cast<LpBackend>(st.range(0));
  LinearProgram lp{-S().normal_velocity, S().W, -ExternalWrench({0, -1})};
  for (auto _ : st) benchmark::DoNotOptimize(SolveLp(lp, backend));
  st.SetLabel(std::string(ToString(backend)) + ", 3x4");
}
BENCHMARK(BM_SingleLp)
    ->Arg(static_cast<int>(LpBackend::kClp))
    ->Arg(static_cast<int>(LpBackend::kEnumeration));

void BM_ClassifyGrasp(benchmark::State& st) {
  const auto backend = static_cast<LpBackend>(st.range(0));
  for (auto _ : st) benchmark::DoNotOptimize(ClassifyGrasp(S().W, {0, -1}, 22.0, backend));
  st.SetLabel(std::string(ToString(backend)));
}
BENCHMARK(BM_ClassifyGrasp)
    ->Arg(static_cast<int>(LpBackend::kClp))
    ->Arg(static_cast<int>(LpBackend::kEnumeration));

void BM_MinNormForces(benchmark::State& st) {
  for (auto _ : st) benchmark::DoNotOptimize(MinNormBalancingForces(S().W, {0, -1}));
}
BENCHMARK(BM_MinNormForces);

void BM_NewtonPoseSolve(benchmark::State& st) {
  const PoseProblem p = S().Problem();
  for (auto _ : st) benchmark::DoNotOptimize(SolvePoseNewton(p));
  st.SetLabel(std::to_string(p.maintained.size()) + " maintained contacts");
}
BENCHMARK(BM_NewtonPoseSolve);

void BM_IpoptPoseSolve(benchmark::State& st) {
  const PoseProblem p = S().Problem();
  for (auto _ : st) benchmark::DoNotOptimize(SolvePoseIpopt(p));
}
BENCHMARK(BM_IpoptPoseSolve)->Unit(benchmark::kMicrosecond);

void BM_QuasiStaticIncrement(benchmark::State& st) {
  const std::vector<double> target = {S().state.joints_rad[0] - geometry::DegToRad(0.1),
                                      S().state.joints_rad[1] - geometry::DegToRad(0.05)};
  for (auto _ : st)
    benchmark::DoNotOptimize(MoveFingers(S().hand, S().finder, {0, -1}, S().state, target));
  st.SetLabel("contacts + LP + pose + checks");
}
BENCHMARK(BM_QuasiStaticIncrement)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace regrasp::mechanics
