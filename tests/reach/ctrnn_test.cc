#include "regrasp/reach/ctrnn.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "regrasp/base/check.h"
#include "regrasp/base/random.h"

namespace regrasp::reach {
namespace {

double Logistic(double x) { return 1.0 / (1.0 + std::exp(-x)); }

CtrnnParams Single(double tau_s, double bias, double self_weight, double gain) {
  CtrnnParams p;
  p.neurons = 1;
  p.inputs = 1;
  p.tau_s = {tau_s};
  p.bias = {bias};
  p.weight = {self_weight};
  p.input_gain = {gain};
  return p;
}

CtrnnParams Random(int n, int inputs, double tau_s, base::Rng& rng) {
  CtrnnParams p;
  p.neurons = n;
  p.inputs = inputs;
  for (int i = 0; i < n; ++i) {
    p.tau_s.push_back(tau_s > 0 ? tau_s : 0.01 * std::pow(400.0, rng.Uniform01()));
    p.bias.push_back(rng.Uniform(-3, 3));
  }
  for (int i = 0; i < n * n; ++i) p.weight.push_back(rng.Uniform(-8, 8));
  for (int i = 0; i < n * inputs; ++i) p.input_gain.push_back(rng.Uniform(-5, 5));
  return p;
}

// A neuron without recurrence under constant input follows y(t) = g u (1 - e^(-t / tau)) exactly:
// the exponential Euler step is exact for a constant drive (1e-12 after 100 steps).
TEST(CtrnnTest, OneNeuronConstantInputMatchesClosedForm) {
  const double tau = 0.37, g = 1.5, u = 0.8, dt = 0.01;
  Ctrnn net(Single(tau, 0.4, 0.0, g));
  const std::array<double, 1> in{u};
  for (int k = 1; k <= 100; ++k) {
    net.Step(dt, in);
    const double expect = g * u * (1.0 - std::exp(-k * dt / tau));
    ASSERT_NEAR(net.State()[0], expect, 1e-12) << "step " << k;
  }
  EXPECT_NEAR(net.Output(0), Logistic(net.State()[0] + 0.4), 1e-15);
}

// Two coupled neurons: two steps computed by hand from the update rule
// y' = s + (y - s) e^(-dt / tau), s_i = sum_j w_ji sigma(y_j + theta_j) + sum_k g_ki u_k.
TEST(CtrnnTest, TwoNeuronsMatchHandComputedSteps) {
  CtrnnParams p;
  p.neurons = 2;
  p.inputs = 2;
  p.tau_s = {0.5, 0.02};
  p.bias = {1.0, -2.0};
  // weight[j * 2 + i] = w_ji: w_00 = 2, w_01 = -3 (0 -> 1), w_10 = 4 (1 -> 0), w_11 = 0.5.
  p.weight = {2.0, -3.0, 4.0, 0.5};
  // input_gain[k * 2 + i] = g_ki: g_00 = 1, g_01 = -1, g_10 = 0.5, g_11 = 2.
  p.input_gain = {1.0, -1.0, 0.5, 2.0};
  Ctrnn net(p);
  const double dt = 0.01;
  const std::array<double, 2> u{0.3, -0.7};
  double y0 = 0.0, y1 = 0.0;
  for (int step = 0; step < 2; ++step) {
    const double o0 = Logistic(y0 + 1.0), o1 = Logistic(y1 - 2.0);
    const double s0 = 2.0 * o0 + 4.0 * o1 + 1.0 * 0.3 + 0.5 * -0.7;
    const double s1 = -3.0 * o0 + 0.5 * o1 + -1.0 * 0.3 + 2.0 * -0.7;
    y0 = s0 + (y0 - s0) * std::exp(-dt / 0.5);
    y1 = s1 + (y1 - s1) * std::exp(-dt / 0.02);
    net.Step(dt, u);
    EXPECT_NEAR(net.State()[0], y0, 1e-14) << "step " << step;
    EXPECT_NEAR(net.State()[1], y1, 1e-14) << "step " << step;
    EXPECT_NEAR(net.Output(0), Logistic(y0 + 1.0), 1e-15);
    EXPECT_NEAR(net.Output(1), Logistic(y1 - 2.0), 1e-15);
  }
}

// At tau = dt = 0.01 s a strongly self-inhibiting neuron (w = -8) still converges monotonically to
// its fixed point y* = -8 sigma(y* + theta) + I (found by bisection), where forward Euler
// (y += (dt / tau) (-y + s) = s, memoryless) would oscillate around it.
TEST(CtrnnTest, StableAtSmallestTimeConstant) {
  const double theta = 0.5, gain = 2.0, u = 1.0;
  Ctrnn net(Single(0.01, theta, -8.0, gain));
  double lo = -20, hi = 20;  // f(y) = y + 8 sigma(y + theta) - I is increasing
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (mid + 8.0 * Logistic(mid + theta) - gain * u > 0 ? hi : lo) = mid;
  }
  const double fixed = 0.5 * (lo + hi);
  const std::array<double, 1> in{u};
  double previous_error = std::abs(net.State()[0] - fixed);
  for (int k = 0; k < 300; ++k) {
    net.Step(0.01, in);
    ASSERT_TRUE(std::isfinite(net.State()[0]));
    const double error = std::abs(net.State()[0] - fixed);
    ASSERT_LE(error, previous_error + 1e-15) << "step " << k;
    previous_error = error;
  }
  EXPECT_NEAR(net.State()[0], fixed, 1e-9);
}

// Every state stays inside the drive's bounds |y_i| <= sum_j |w_ji| + sum_k |g_ki u_k| (a convex
// combination of y and the drive each step) for 8 random neurons at tau = dt for 2000 steps.
TEST(CtrnnTest, StateBoundedByDrive) {
  base::Rng rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const CtrnnParams p = Random(8, 3, 0.01, rng);
    Ctrnn net(p);
    std::array<double, 3> u{};
    for (int step = 0; step < 2000; ++step) {
      for (double& x : u) x = rng.Uniform(-2, 2);
      net.Step(0.01, u);
      for (int i = 0; i < 8; ++i) {
        double bound = 0.0;
        for (int j = 0; j < 8; ++j) bound += std::abs(p.weight[j * 8 + i]);
        for (int k = 0; k < 3; ++k) bound += 2.0 * std::abs(p.input_gain[k * 8 + i]);
        ASSERT_LE(std::abs(net.State()[i]), bound + 1e-12);
      }
    }
  }
}

// First order: against a dt = 1e-5 reference over 1 s, halving dt from 0.01 s about halves the
// error of a random 4-neuron network (ratio in [1.6, 3]: first order gives 2, second order 4).
TEST(CtrnnTest, FirstOrderConvergence) {
  base::Rng rng(11);
  const CtrnnParams p = Random(4, 1, 0.0, rng);
  const std::array<double, 1> u{0.7};
  auto run = [&](double dt) {
    Ctrnn net(p);
    const int steps = static_cast<int>(std::lround(1.0 / dt));
    for (int k = 0; k < steps; ++k) net.Step(dt, u);
    return std::vector<double>(net.State().begin(), net.State().end());
  };
  const std::vector<double> ref = run(1e-5);
  auto error = [&](double dt) {
    const std::vector<double> y = run(dt);
    double e = 0;
    for (int i = 0; i < 4; ++i) e = std::max(e, std::abs(y[i] - ref[i]));
    return e;
  };
  const double e1 = error(0.01), e2 = error(0.005);
  EXPECT_GT(e1, 1e-6);  // the scheme is not accidentally exact here
  EXPECT_GE(e1 / e2, 1.6);
  EXPECT_LE(e1 / e2, 3.0);  // measured 2.48 (pre-asymptotic: the fastest tau is near dt)
}

// Reset returns the state to 0 and the outputs to sigma(theta).
TEST(CtrnnTest, ResetRestoresInitialState) {
  base::Rng rng(5);
  Ctrnn net(Random(5, 2, 0.0, rng));
  const std::array<double, 2> u{1.0, -1.0};
  for (int k = 0; k < 10; ++k) net.Step(0.01, u);
  EXPECT_NE(net.State()[0], 0.0);
  net.Reset();
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(net.State()[i], 0.0);
    EXPECT_EQ(net.Output(i), Logistic(net.params().bias[i]));
  }
}

// Inconsistent sizes, non-positive tau and wrong input counts are internal errors.
TEST(CtrnnTest, RejectsBadParameters) {
  CtrnnParams p = Single(0.1, 0, 0, 1);
  p.tau_s = {0.0};
  EXPECT_THROW(Ctrnn{p}, base::InternalError);
  p = Single(0.1, 0, 0, 1);
  p.weight = {1.0, 2.0};
  EXPECT_THROW(Ctrnn{p}, base::InternalError);
  p = Single(0.1, 0, 0, 1);
  p.bias = {std::nan("")};
  EXPECT_THROW(Ctrnn{p}, base::InternalError);
  Ctrnn net(Single(0.1, 0, 0, 1));
  const std::array<double, 2> two{1, 2};
  EXPECT_THROW(net.Step(0.01, two), base::InternalError);
  EXPECT_THROW(net.Output(1), base::InternalError);
}

}  // namespace
}  // namespace regrasp::reach
