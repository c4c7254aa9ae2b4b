// Experiment files (formats/experiment_file.h): YAML text -> validated reach::ExperimentDef.
// Property: what parses satisfies the header's documented domains and cross-key checks (there is
// no experiment writer to round-trip through).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_target.h"
#include "regrasp/formats/experiment_file.h"

namespace regrasp::fuzz {

TargetInfo Target() {
  TargetInfo t{"experiment", InputKind::kText, {}};
  for (const char* file : {"scenes/reach-fsb.yaml", "scenes/reach-fsu.yaml",
                           "scenes/reach-ucb.yaml", "scenes/reach-ucu.yaml"})
    t.seeds.push_back(SourceFile(file));
  return t;
}

namespace {

void Expect(bool ok, const char* what) {
  if (!ok) Finding(std::string("ParseExperiment accepted an experiment where ") + what);
}

bool InRange(const reach::Range& r, double lo, double hi) {
  return std::isfinite(r.lo) && std::isfinite(r.hi) && r.lo <= r.hi && r.lo >= lo && r.hi <= hi;
}

}  // namespace
}  // namespace regrasp::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace regrasp;
  using fuzz::Expect;
  using fuzz::InRange;
  using L = formats::ExperimentLimits;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  reach::ExperimentDef d;
  if (!fuzz::AcceptsOrRejects("ParseExperiment",
                              [&] { d = formats::ParseExperiment(text, "fuzz.yaml"); }))
    return 0;
  fuzz::NoteAccepted();
  const reach::ArmDef& a = d.arm;
  for (double len : {a.upper_length_m, a.lower_length_m, a.radius_m, a.hand_size_m})
    Expect(len > 0 && len <= L::kMaxLengthM, "a length is outside (0, 10] m");
  for (double m : {a.upper_mass_kg, a.lower_mass_kg, a.hand_mass_kg})
    Expect(m > 0 && m <= L::kMaxMassKg, "a mass is outside (0, 1000] kg");
  Expect(2 * a.radius_m < a.upper_length_m && 2 * a.radius_m < a.lower_length_m,
         "the capsule radius is not below half of each segment");
  Expect(a.shoulder_lower_rad <= 0 && 0 <= a.shoulder_upper_rad &&
             a.shoulder_lower_rad < a.shoulder_upper_rad,
         "0 is not inside the shoulder range");
  Expect(a.elbow_lower_rad <= 0 && 0 <= a.elbow_upper_rad && a.elbow_lower_rad < a.elbow_upper_rad,
         "0 is not inside the elbow range");
  Expect(a.max_torque_nm > 0 && a.max_torque_nm <= L::kMaxTorqueNm, "max_torque_nm out of range");
  Expect(a.joint_damping_nms_rad >= 0 && a.joint_damping_nms_rad <= L::kMaxDampingNmsRad,
         "joint damping out of range");
  const reach::ControllerDef& c = d.controller;
  Expect(c.neurons >= L::kMinNeurons && c.neurons <= L::kMaxNeurons, "neurons out of range");
  Expect(InRange(c.tau_s, 0, L::kMaxTauS) && c.tau_s.lo > 0, "the tau range is not in (0, 1e3]");
  Expect(InRange(c.motor_gain, 0, L::kMaxGain), "the motor gain range is not in [0, 1e3]");
  for (const reach::Range* r : {&c.weight, &c.bias, &c.input_gain, &c.synergy})
    Expect(InRange(*r, -L::kMaxGain, L::kMaxGain), "a gain range is not within +-1e3");
  Expect(c.settle_steps >= 0 && c.settle_steps <= L::kMaxSettleSteps, "settle_steps out of range");
  const reach::SearchDef& s = d.search;
  Expect(s.population >= 2 && s.population <= L::kMaxPopulation && s.population % 2 == 0,
         "the population is not even in [2, 10000]");
  Expect(s.tournaments >= 0 && s.tournaments <= L::kMaxTournaments, "tournaments out of range");
  for (double v : {s.recombination, s.mutation_probability, s.mutation_sd})
    Expect(std::isfinite(v), "a search number is not finite");
  const reach::TrialsDef& t = d.trials;
  Expect(t.targets >= 1 && t.targets <= L::kMaxTargets, "targets out of range");
  Expect(t.min_steps >= 1 && t.min_steps <= t.max_steps && t.max_steps <= L::kMaxSteps,
         "min_steps <= max_steps within [1, 1e6] fails");
  Expect(t.dt_s > 0 && t.dt_s <= L::kMaxDtS, "dt_s is not in (0, 1]");
  Expect(std::isfinite(t.target_angle_lo_rad) && std::isfinite(t.target_angle_hi_rad) &&
             t.target_angle_lo_rad <= t.target_angle_hi_rad,
         "the target angle range is reversed or not finite");
  Expect(InRange(t.target_distance_fraction, 0, 1),
         "target_distance_fraction is not within [0, 1]");
  Expect(d.fitness.std_penalty >= 0 && d.fitness.std_penalty <= L::kMaxStdPenalty,
         "std_penalty is not in [0, 10]");
  return 0;
}
