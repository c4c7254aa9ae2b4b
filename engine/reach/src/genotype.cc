#include "regrasp/reach/genotype.h"

#include <cmath>

#include "regrasp/base/check.h"

namespace regrasp::reach {
namespace {

double Linear(const Range& r, double gene) { return r.lo + gene * (r.hi - r.lo); }

// tau = lo (hi / lo)^gene: equal gene steps multiply tau by equal factors, so the fast end of
// [0.01, 4] s gets as many genes' worth of resolution as the slow end.
double Exponential(const Range& r, double gene) { return r.lo * std::pow(r.hi / r.lo, gene); }

std::string Indexed(const std::string& prefix, int i) {
  return prefix + "[" + std::to_string(i) + "]";
}

}  // namespace

int GenesPerArm(const ExperimentDef& def) {
  const int n = def.controller.neurons;
  REGRASP_DEMAND_MSG(n >= 4, "controller.neurons " + std::to_string(n));
  return kControllerInputs * n + n + n + n * n + 2 + (HasForcedSynergy(def.variant) ? 1 : 0);
}

int GenotypeLength(const ExperimentDef& def) { return ArmCount(def.variant) * GenesPerArm(def); }

std::vector<std::string> GeneNames(const ExperimentDef& def) {
  const int n = def.controller.neurons;
  std::vector<std::string> names;
  names.reserve(static_cast<std::size_t>(GenotypeLength(def)));
  for (int a = 0; a < ArmCount(def.variant); ++a) {
    const std::string arm = "arm" + std::to_string(a);
    for (int k = 0; k < kControllerInputs; ++k)
      for (int i = 0; i < n; ++i) names.push_back(Indexed(Indexed(arm + ".g", k), i));
    for (int i = 0; i < n; ++i) names.push_back(Indexed(arm + ".tau", i));
    for (int i = 0; i < n; ++i) names.push_back(Indexed(arm + ".bias", i));
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) names.push_back(Indexed(Indexed(arm + ".w", j), i));
    names.push_back(arm + ".motor.shoulder");
    names.push_back(arm + ".motor.elbow");
    if (HasForcedSynergy(def.variant)) names.push_back(arm + ".synergy");
  }
  REGRASP_DEMAND(names.size() == static_cast<std::size_t>(GenotypeLength(def)));
  return names;
}

Agent Decode(const ExperimentDef& def, std::span<const double> genes) {
  REGRASP_DEMAND_MSG(genes.size() == static_cast<std::size_t>(GenotypeLength(def)),
                     "genotype of " + std::to_string(genes.size()) + " genes, expected " +
                         std::to_string(GenotypeLength(def)));
  for (double g : genes) REGRASP_DEMAND_MSG(g >= 0.0 && g <= 1.0, "gene " + std::to_string(g));
  const ControllerDef& c = def.controller;
  const int n = c.neurons;
  Agent agent;
  std::size_t at = 0;  // the one read position: every parameter advances it (defect 2)
  auto next = [&] { return genes[at++]; };
  for (int a = 0; a < ArmCount(def.variant); ++a) {
    ArmController arm;
    CtrnnParams& p = arm.ctrnn;
    p.neurons = n;
    p.inputs = kControllerInputs;
    for (int ki = 0; ki < kControllerInputs * n; ++ki)
      p.input_gain.push_back(Linear(c.input_gain, next()));
    for (int i = 0; i < n; ++i) p.tau_s.push_back(Exponential(c.tau_s, next()));
    for (int i = 0; i < n; ++i) p.bias.push_back(Linear(c.bias, next()));
    for (int ji = 0; ji < n * n; ++ji) p.weight.push_back(Linear(c.weight, next()));
    arm.shoulder_gain = Linear(c.motor_gain, next());
    arm.elbow_gain = Linear(c.motor_gain, next());
    if (HasForcedSynergy(def.variant)) arm.synergy = Linear(c.synergy, next());
    agent.arms.push_back(std::move(arm));
  }
  REGRASP_DEMAND(at == genes.size());
  return agent;
}

}  // namespace regrasp::reach
