#include "regrasp/reach/genotype.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "regrasp/base/check.h"

namespace regrasp::reach {
namespace {

ExperimentDef Def(Variant v, int neurons = 8) {
  ExperimentDef def;
  def.variant = v;
  def.controller.neurons = neurons;
  return def;
}

// Every decoded parameter under the name the header's layout gives it (built here independently
// of GeneNames, from the header's index conventions).
std::map<std::string, double> Flatten(const Agent& agent) {
  std::map<std::string, double> out;
  for (std::size_t a = 0; a < agent.arms.size(); ++a) {
    const std::string arm = "arm" + std::to_string(a);
    const ArmController& c = agent.arms[a];
    const int n = c.ctrnn.neurons;
    auto at = [](const std::string& s, int i) { return s + "[" + std::to_string(i) + "]"; };
    for (int k = 0; k < 3; ++k)
      for (int i = 0; i < n; ++i) out[at(at(arm + ".g", k), i)] = c.ctrnn.input_gain[k * n + i];
    for (int i = 0; i < n; ++i) out[at(arm + ".tau", i)] = c.ctrnn.tau_s[i];
    for (int i = 0; i < n; ++i) out[at(arm + ".bias", i)] = c.ctrnn.bias[i];
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) out[at(at(arm + ".w", j), i)] = c.ctrnn.weight[j * n + i];
    out[arm + ".motor.shoulder"] = c.shoulder_gain;
    out[arm + ".motor.elbow"] = c.elbow_gain;
    if (c.synergy) out[arm + ".synergy"] = *c.synergy;
  }
  return out;
}

// Lengths: 3N + N + N + N^2 + 2 per arm (+1 with a synergy), two arms concatenated.
TEST(GenotypeTest, Lengths) {
  EXPECT_EQ(GenesPerArm(Def(Variant::kUcu)), 24 + 8 + 8 + 64 + 2);
  EXPECT_EQ(GenesPerArm(Def(Variant::kFsu)), 107);
  EXPECT_EQ(GenotypeLength(Def(Variant::kUcu)), 106);
  EXPECT_EQ(GenotypeLength(Def(Variant::kFsu)), 107);
  EXPECT_EQ(GenotypeLength(Def(Variant::kUcb)), 212);
  EXPECT_EQ(GenotypeLength(Def(Variant::kFsb)), 214);
  EXPECT_EQ(GenotypeLength(Def(Variant::kUcu, 4)), 12 + 4 + 4 + 16 + 2);
  EXPECT_THROW(GenesPerArm(Def(Variant::kUcu, 3)),
               base::InternalError);  // no room for 2 motor pairs
}

// Names: one per gene, all distinct, at the header's positions.
TEST(GenotypeTest, Names) {
  const std::vector<std::string> names = GeneNames(Def(Variant::kFsb));
  ASSERT_EQ(names.size(), 214u);
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), 214u);
  EXPECT_EQ(names[0], "arm0.g[0][0]");
  EXPECT_EQ(names[8 + 3], "arm0.g[1][3]");
  EXPECT_EQ(names[24], "arm0.tau[0]");
  EXPECT_EQ(names[32 + 7], "arm0.bias[7]");
  EXPECT_EQ(names[40 + 1 * 8 + 2], "arm0.w[1][2]");
  EXPECT_EQ(names[104], "arm0.motor.shoulder");
  EXPECT_EQ(names[105], "arm0.motor.elbow");
  EXPECT_EQ(names[106], "arm0.synergy");
  EXPECT_EQ(names[107], "arm1.g[0][0]");
  EXPECT_EQ(names[213], "arm1.synergy");
  EXPECT_EQ(GeneNames(Def(Variant::kUcu)).back(), "arm0.motor.elbow");
}

// Each gene moves exactly one decoded parameter, the one its name says (so no two parameters
// share a gene: the seed's K read the second motor gain's gene, defect 2).
TEST(GenotypeTest, EachGeneDrivesOnlyItsNamedParameter) {
  for (Variant v : {Variant::kFsu, Variant::kFsb, Variant::kUcb}) {
    const ExperimentDef def = Def(v, 5);
    const std::vector<std::string> names = GeneNames(def);
    const std::vector<double> zeros(names.size(), 0.0);
    const std::map<std::string, double> base = Flatten(Decode(def, zeros));
    ASSERT_EQ(base.size(), names.size());
    for (std::size_t g = 0; g < names.size(); ++g) {
      std::vector<double> genes = zeros;
      genes[g] = 1.0;
      const std::map<std::string, double> moved = Flatten(Decode(def, genes));
      for (const auto& [name, value] : moved) {
        if (name == names[g])
          EXPECT_NE(value, base.at(name)) << name;
        else
          ASSERT_EQ(value, base.at(name)) << "gene " << names[g] << " moved " << name;
      }
    }
  }
}

// Every gene at 0, 1 and 0.5 decodes to the paper's range ends and midpoint (tau: 0.01 s, 4 s and
// the geometric mean 0.2 s — the seed's 10^[0,4] gave [1, 10^4], defect 3; input gains, motor
// gains and K in the paper's ranges, not the code's, defect 4).
TEST(GenotypeTest, RangesAtEndsAndMidpoint) {
  const ExperimentDef def = Def(Variant::kFsb);
  struct Expect {
    double tau, w, bias, g, motor, k;
  };
  for (const auto& [gene, e] : {std::pair{0.0, Expect{0.01, -8, -3, -5, 0.1, 2.5}},
                                std::pair{1.0, Expect{4.0, 8, 3, 5, 10, 3.0}},
                                std::pair{0.5, Expect{0.2, 0, 0, 0, 5.05, 2.75}}}) {
    const Agent agent = Decode(def, std::vector<double>(GenotypeLength(def), gene));
    ASSERT_EQ(agent.arms.size(), 2u);
    for (const ArmController& c : agent.arms) {
      ASSERT_EQ(c.ctrnn.neurons, 8);
      ASSERT_EQ(c.ctrnn.inputs, 3);
      for (double t : c.ctrnn.tau_s) EXPECT_NEAR(t, e.tau, 1e-12 * e.tau) << gene;
      for (double w : c.ctrnn.weight) EXPECT_NEAR(w, e.w, 1e-12) << gene;
      for (double b : c.ctrnn.bias) EXPECT_NEAR(b, e.bias, 1e-12) << gene;
      for (double g : c.ctrnn.input_gain) EXPECT_NEAR(g, e.g, 1e-12) << gene;
      EXPECT_NEAR(c.shoulder_gain, e.motor, 1e-12) << gene;
      EXPECT_NEAR(c.elbow_gain, e.motor, 1e-12) << gene;
      ASSERT_TRUE(c.synergy.has_value());
      EXPECT_NEAR(*c.synergy, e.k, 1e-12) << gene;
    }
  }
}

// tau is exponential: a gene of 0.25 gives 0.01 * 400^0.25 = 0.0447 s; the rest is linear
// (weight at gene 0.25: -8 + 0.25 * 16 = -4).
TEST(GenotypeTest, TauExponentialOthersLinear) {
  const ExperimentDef def = Def(Variant::kUcu);
  const Agent agent = Decode(def, std::vector<double>(106, 0.25));
  EXPECT_NEAR(agent.arms[0].ctrnn.tau_s[3], 0.01 * std::pow(400.0, 0.25), 1e-15);
  EXPECT_NEAR(agent.arms[0].ctrnn.weight[10], -4.0, 1e-12);
  EXPECT_FALSE(agent.arms[0].synergy.has_value());
}

// K follows its own gene only: sweeping the motor genes leaves K unchanged and sweeping K's gene
// leaves both motor gains unchanged (defect 2).
TEST(GenotypeTest, SynergyIndependentOfMotorGains) {
  const ExperimentDef def = Def(Variant::kFsu);
  std::vector<double> genes(107, 0.3);
  const double k0 = *Decode(def, genes).arms[0].synergy;
  for (double m : {0.0, 0.5, 1.0}) {
    genes[104] = m;
    genes[105] = 1.0 - m;
    const ArmController c = Decode(def, genes).arms[0];
    EXPECT_EQ(*c.synergy, k0);
    EXPECT_NEAR(c.elbow_gain, 0.1 + (1.0 - m) * 9.9, 1e-12);
  }
  genes[104] = genes[105] = 0.3;
  for (double k : {0.0, 0.2, 1.0}) {
    genes[106] = k;
    const ArmController c = Decode(def, genes).arms[0];
    EXPECT_NEAR(*c.synergy, 2.5 + 0.5 * k, 1e-12);
    EXPECT_NEAR(c.shoulder_gain, 0.1 + 0.3 * 9.9, 1e-12);
    EXPECT_NEAR(c.elbow_gain, 0.1 + 0.3 * 9.9, 1e-12);
  }
}

// A genotype of the wrong length or with a gene outside [0, 1] is an internal error.
TEST(GenotypeTest, RejectsBadGenes) {
  const ExperimentDef def = Def(Variant::kUcu);
  EXPECT_THROW(Decode(def, std::vector<double>(105, 0.5)), base::InternalError);
  std::vector<double> genes(106, 0.5);
  genes[7] = 1.0 + 1e-9;
  EXPECT_THROW(Decode(def, genes), base::InternalError);
  genes[7] = std::nan("");
  EXPECT_THROW(Decode(def, genes), base::InternalError);
}

}  // namespace
}  // namespace regrasp::reach
