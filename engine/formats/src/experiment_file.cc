// Experiment and study file readers (experiment_file.h). The YAML rules (numbers, keys, marks,
// one document, the format line) are yaml_reader's; this file knows the schema and its domains.
#include "regrasp/formats/experiment_file.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <set>
#include <string>

#include "regrasp/base/check.h"
#include "regrasp/base/files.h"
#include "regrasp/geometry/pose2.h"
#include "yaml_reader.h"

namespace regrasp::formats {
namespace {

using base::FormatNumber;
using internal::Guarded;
using internal::YamlMap;
using internal::YamlReader;
using internal::YamlValue;
using L = ExperimentLimits;

constexpr std::string_view kExperimentFormat = "regrasp.experiment/1";
constexpr std::string_view kStudyFormat = "regrasp.study/1";
constexpr std::uintmax_t kMaxFileBytes = 1u << 20;
constexpr double kMaxAbs = std::numeric_limits<double>::max();

constexpr std::array<std::string_view, 11> kTopKeys = {
    "format", "name",       "description", "variant", "seed",   "body",
    "arm",    "controller", "search",      "trials",  "fitness"};
constexpr std::array<std::string_view, 2> kBodyKeys = {"shoulder_x_m", "half_depth_m"};
constexpr std::array<std::string_view, 11> kArmKeys = {
    "upper_length_m", "lower_length_m",       "radius_m",
    "upper_mass_kg",  "lower_mass_kg",        "hand_size_m",
    "hand_mass_kg",   "shoulder_limits_deg",  "elbow_limits_deg",
    "max_torque_nm",  "joint_damping_nms_rad"};
constexpr std::array<std::string_view, 8> kControllerKeys = {
    "neurons", "tau_s", "weight", "bias", "input_gain", "motor_gain", "synergy", "settle_steps"};
constexpr std::array<std::string_view, 6> kSearchKeys = {
    "method", "population", "recombination", "mutation_probability", "mutation_sd", "tournaments"};
constexpr std::array<std::string_view, 6> kTrialsKeys = {
    "targets", "min_steps", "max_steps", "dt_s", "target_angle_deg", "target_distance_fraction"};
constexpr std::array<std::string_view, 1> kFitnessKeys = {"std_penalty"};
constexpr std::array<std::string_view, 4> kVariants = {"ucu", "fsu", "ucb", "fsb"};
constexpr std::array<std::string_view, 2> kMethods = {"microbial", "cma-es"};

constexpr std::array<std::string_view, 8> kStudyKeys = {
    "format", "name",        "description", "experiments",
    "seeds",  "tournaments", "methods",     "retest_targets"};
constexpr std::array<std::string_view, 2> kSeedsKeys = {"count", "first"};

class ExperimentParser {
 public:
  explicit ExperimentParser(const YamlReader& r) : r_(r) {}

  reach::ExperimentDef Parse(const YAML::Node& document) const {
    const YamlValue root{document, document.Mark(), ""};
    const YamlMap top(r_, root, kTopKeys);
    reach::ExperimentDef def;
    def.name = r_.PlainName(top.Require("name"));
    if (auto d = top.Get("description")) def.description = r_.String(*d);
    const YamlValue variant = top.Require("variant");
    def.variant = *reach::ParseVariant(r_.Choice(variant, kVariants));
    if (auto s = top.Get("seed")) def.seed = r_.Unsigned64(*s);
    if (auto b = top.Get("body")) Body(*b, def.body);
    if (auto a = top.Get("arm")) Arm(*a, def.arm);
    if (auto c = top.Get("controller")) Controller(*c, def.controller);
    if (auto s = top.Get("search")) Search(*s, def.search);
    if (auto t = top.Get("trials")) Trials(*t, def.trials);
    if (auto f = top.Get("fitness")) Fitness(*f, def.fitness);
    return def;
  }

 private:
  double Length(const YamlMap& m, std::string_view key, double fallback) const {
    if (auto v = m.Get(key)) return r_.Positive(*v, L::kMaxLengthM);
    return fallback;
  }
  double Mass(const YamlMap& m, std::string_view key, double fallback) const {
    if (auto v = m.Get(key)) return r_.Positive(*v, L::kMaxMassKg);
    return fallback;
  }

  void Body(const YamlValue& v, reach::BodyDef& def) const {
    const YamlMap m(r_, v, kBodyKeys);
    def.shoulder_x_m = Length(m, "shoulder_x_m", def.shoulder_x_m);
    def.half_depth_m = Length(m, "half_depth_m", def.half_depth_m);
  }

  // A joint range in degrees with the neutral pose (0) inside it; returned in radians.
  void JointRange(const YamlMap& m, std::string_view key, double& lo_rad, double& hi_rad) const {
    const auto v = m.Get(key);
    if (!v) return;
    const auto [lo, hi] = r_.Range(*v, kMaxAbs, /*strict=*/true);
    const std::vector<YamlValue> items = r_.Items(*v, "[lo, hi]", 2);
    for (const YamlValue& item : items) {
      const double d = r_.Number(item, kMaxAbs);
      if (std::fabs(d) > L::kMaxJointDeg) {
        r_.Fail(item, "must be in [-180, 180] degrees, got " + r_.Text(item));
      }
    }
    if (lo > 0.0 || hi < 0.0) {
      r_.Fail(*v, "must contain 0 (the neutral pose, arm straight out), got [" + r_.Text(items[0]) +
                      ", " + r_.Text(items[1]) + "]");
    }
    lo_rad = geometry::DegToRad(lo);
    hi_rad = geometry::DegToRad(hi);
  }

  void Arm(const YamlValue& v, reach::ArmDef& def) const {
    const YamlMap m(r_, v, kArmKeys);
    def.upper_length_m = Length(m, "upper_length_m", def.upper_length_m);
    def.lower_length_m = Length(m, "lower_length_m", def.lower_length_m);
    def.radius_m = Length(m, "radius_m", def.radius_m);
    def.upper_mass_kg = Mass(m, "upper_mass_kg", def.upper_mass_kg);
    def.lower_mass_kg = Mass(m, "lower_mass_kg", def.lower_mass_kg);
    def.hand_size_m = Length(m, "hand_size_m", def.hand_size_m);
    def.hand_mass_kg = Mass(m, "hand_mass_kg", def.hand_mass_kg);
    JointRange(m, "shoulder_limits_deg", def.shoulder_lower_rad, def.shoulder_upper_rad);
    JointRange(m, "elbow_limits_deg", def.elbow_lower_rad, def.elbow_upper_rad);
    if (auto t = m.Get("max_torque_nm")) def.max_torque_nm = r_.Positive(*t, L::kMaxTorqueNm);
    if (auto d = m.Get("joint_damping_nms_rad")) {
      def.joint_damping_nms_rad = r_.NumberIn(*d, 0.0, L::kMaxDampingNmsRad);
    }
    // A capsule is a core box plus two caps: its end-to-end length must exceed its diameter.
    for (const auto& [key, length] :
         {std::pair<std::string_view, double>{"upper_length_m", def.upper_length_m},
          {"lower_length_m", def.lower_length_m}}) {
      if (!(2.0 * def.radius_m < length)) {
        const bool radius_given = m.Has("radius_m");
        const std::string what = std::string(key) + " " + FormatNumber(length) +
                                 " must exceed twice radius_m " + FormatNumber(def.radius_m) +
                                 " (a capsule needs a core)";
        if (radius_given) r_.Fail(*m.Get("radius_m"), what);
        r_.Fail(m.KeyMark(key), m.Path(key), what);
      }
    }
  }

  enum class Lower { kAny, kNonNegative, kPositive };

  // A decoding range [lo, hi] (lo <= hi) within +-max_abs, its lower end bounded as `lower` says.
  void GeneRange(const YamlMap& m, std::string_view key, reach::Range& range, Lower lower,
                 double max_abs) const {
    const auto v = m.Get(key);
    if (!v) return;
    const auto [lo, hi] = r_.Range(*v, kMaxAbs);
    const std::vector<YamlValue> items = r_.Items(*v, "[lo, hi]", 2);
    for (const YamlValue& item : items) {
      const double d = r_.Number(item, kMaxAbs);
      if (std::fabs(d) > max_abs) {
        r_.Fail(item, "must be in [" + FormatNumber(-max_abs) + ", " + FormatNumber(max_abs) +
                          "], got " + r_.Text(item));
      }
    }
    if (lower == Lower::kPositive && !(lo > 0.0)) {
      r_.Fail(items[0], "must be > 0 (tau is decoded exponentially), got " + r_.Text(items[0]));
    }
    if (lower == Lower::kNonNegative && lo < 0.0) {
      r_.Fail(items[0], "must be >= 0 (a negative gain would swap the antagonist pair), got " +
                            r_.Text(items[0]));
    }
    range = {lo, hi};
  }

  void Controller(const YamlValue& v, reach::ControllerDef& def) const {
    const YamlMap m(r_, v, kControllerKeys);
    if (auto n = m.Get("neurons")) {
      def.neurons = static_cast<int>(r_.Integer(*n, L::kMinNeurons, L::kMaxNeurons));
    }
    GeneRange(m, "tau_s", def.tau_s, Lower::kPositive, L::kMaxTauS);
    GeneRange(m, "weight", def.weight, Lower::kAny, L::kMaxGain);
    GeneRange(m, "bias", def.bias, Lower::kAny, L::kMaxGain);
    GeneRange(m, "input_gain", def.input_gain, Lower::kAny, L::kMaxGain);
    GeneRange(m, "motor_gain", def.motor_gain, Lower::kNonNegative, L::kMaxGain);
    GeneRange(m, "synergy", def.synergy, Lower::kAny, L::kMaxGain);
    if (auto s = m.Get("settle_steps")) {
      def.settle_steps = static_cast<int>(r_.Integer(*s, 0, L::kMaxSettleSteps));
    }
  }

  void Search(const YamlValue& v, reach::SearchDef& def) const {
    const YamlMap m(r_, v, kSearchKeys);
    if (auto s = m.Get("method")) def.method = *reach::ParseSearchMethod(r_.Choice(*s, kMethods));
    if (auto p = m.Get("population")) {
      def.population = static_cast<int>(r_.Integer(*p, 2, L::kMaxPopulation));
      if (def.population % 2 != 0) {
        r_.Fail(*p, "must be even (tournaments pair the population off), got " + r_.Text(*p));
      }
    }
    if (auto p = m.Get("recombination")) def.recombination = r_.NumberIn(*p, 0.0, 1.0);
    if (auto p = m.Get("mutation_probability")) {
      def.mutation_probability = r_.NumberIn(*p, 0.0, 1.0);
    }
    if (auto p = m.Get("mutation_sd")) def.mutation_sd = r_.NumberIn(*p, 0.0, 1.0);
    if (auto t = m.Get("tournaments")) def.tournaments = r_.Integer(*t, 1, L::kMaxTournaments);
  }

  void Trials(const YamlValue& v, reach::TrialsDef& def) const {
    const YamlMap m(r_, v, kTrialsKeys);
    if (auto t = m.Get("targets")) {
      def.targets = static_cast<int>(r_.Integer(*t, 1, L::kMaxTargets));
    }
    const auto min_v = m.Get("min_steps");
    const auto max_v = m.Get("max_steps");
    if (min_v) def.min_steps = static_cast<int>(r_.Integer(*min_v, 1, L::kMaxSteps));
    if (max_v) def.max_steps = static_cast<int>(r_.Integer(*max_v, 1, L::kMaxSteps));
    if (def.min_steps > def.max_steps) {
      const std::string what = "reversed range: min_steps " + std::to_string(def.min_steps) +
                               (min_v ? "" : " (the default)") + " must be <= max_steps " +
                               std::to_string(def.max_steps) + (max_v ? "" : " (the default)");
      if (min_v) r_.Fail(*min_v, what);
      r_.Fail(*max_v, what);
    }
    if (auto d = m.Get("dt_s")) def.dt_s = r_.Positive(*d, L::kMaxDtS);
    if (auto a = m.Get("target_angle_deg")) {
      const auto [lo, hi] = r_.Range(*a, L::kMaxAngleDeg);
      def.target_angle_lo_rad = geometry::DegToRad(lo);
      def.target_angle_hi_rad = geometry::DegToRad(hi);
    }
    if (auto f = m.Get("target_distance_fraction")) {
      const auto [lo, hi] = r_.Range(*f, kMaxAbs);
      const std::vector<YamlValue> items = r_.Items(*f, "[lo, hi]", 2);
      for (const YamlValue& item : items) {
        const double d = r_.Number(item, kMaxAbs);
        if (d < 0.0 || d > 1.0) {
          r_.Fail(item, "must be in [0, 1] (a fraction of the arm's reach), got " + r_.Text(item));
        }
      }
      def.target_distance_fraction = {lo, hi};
    }
  }

  void Fitness(const YamlValue& v, reach::FitnessDef& def) const {
    const YamlMap m(r_, v, kFitnessKeys);
    if (auto p = m.Get("std_penalty")) def.std_penalty = r_.NumberIn(*p, 0.0, L::kMaxStdPenalty);
  }

  const YamlReader& r_;
};

StudyDef ParseStudyDocument(const YamlReader& r, const YAML::Node& document,
                            const std::filesystem::path& base_dir) {
  const YamlValue root{document, document.Mark(), ""};
  const YamlMap top(r, root, kStudyKeys);
  StudyDef def;
  def.name = r.PlainName(top.Require("name"));
  if (auto d = top.Get("description")) def.description = r.String(*d);
  const YamlValue list = top.Require("experiments");
  const std::vector<YamlValue> items = r.Items(list, "a list of experiment files", 64);
  if (items.empty()) r.Fail(list, "a study needs at least one experiment, got an empty list");
  std::set<std::filesystem::path> seen;
  for (const YamlValue& item : items) {
    const std::string text = r.String(item);
    if (text.empty()) r.Fail(item, "expected a file name, got an empty string");
    std::filesystem::path p(text);
    if (p.is_relative()) p = base_dir / p;
    p = p.lexically_normal();
    if (!seen.insert(p).second) {
      r.Fail(item, "the experiment file '" + r.Text(item) + "' is listed twice");
    }
    def.experiments.push_back(p);
  }
  if (auto s = top.Get("seeds")) {
    const YamlMap seeds(r, *s, kSeedsKeys);
    if (auto c = seeds.Get("count")) def.seed_count = static_cast<int>(r.Integer(*c, 1, 1000));
    if (auto f = seeds.Get("first")) {
      def.first_seed = r.Unsigned64(*f);
      if (def.first_seed > std::numeric_limits<std::uint64_t>::max() -
                               static_cast<std::uint64_t>(def.seed_count - 1)) {
        r.Fail(*f, "first + count - 1 must fit 64 bits, got first " + r.Text(*f));
      }
    }
  }
  if (auto t = top.Get("tournaments")) {
    def.tournaments = r.Integer(*t, 1, ExperimentLimits::kMaxTournaments);
  }
  if (auto m = top.Get("methods")) {
    const std::vector<YamlValue> methods = r.Items(*m, "a list of search methods", 2);
    if (methods.empty()) r.Fail(*m, "give at least one method, or leave the key out");
    for (const YamlValue& item : methods) {
      const reach::SearchMethod method = *reach::ParseSearchMethod(r.Choice(item, kMethods));
      if (std::find(def.methods.begin(), def.methods.end(), method) != def.methods.end()) {
        r.Fail(item, "the method '" + r.Text(item) + "' is listed twice");
      }
      def.methods.push_back(method);
    }
  }
  if (auto t = top.Get("retest_targets")) {
    def.retest_targets = static_cast<int>(r.Integer(*t, 1, ExperimentLimits::kMaxTargets * 10));
  }
  return def;
}

}  // namespace

reach::ExperimentDef ParseExperiment(std::string_view yaml_text, std::string_view source_name) {
  const YamlReader reader{std::string(source_name)};
  return Guarded(reader, "experiment", [&] {
    const YAML::Node document =
        internal::LoadDocument(reader, yaml_text, kExperimentFormat, "experiment");
    return ExperimentParser(reader).Parse(document);
  });
}

reach::ExperimentDef LoadExperimentFile(const std::filesystem::path& path) {
  return ParseExperiment(base::ReadFile(path, {"experiment", kMaxFileBytes}), path.string());
}

StudyDef ParseStudy(std::string_view yaml_text, std::string_view source_name,
                    const std::filesystem::path& base_dir) {
  const YamlReader reader{std::string(source_name)};
  return Guarded(reader, "study", [&] {
    const YAML::Node document = internal::LoadDocument(reader, yaml_text, kStudyFormat, "study");
    return ParseStudyDocument(reader, document, base_dir);
  });
}

StudyDef LoadStudyFile(const std::filesystem::path& path) {
  return ParseStudy(base::ReadFile(path, {"study", kMaxFileBytes}), path.string(),
                    path.parent_path());
}

}  // namespace regrasp::formats
