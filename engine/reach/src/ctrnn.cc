#include "regrasp/reach/ctrnn.h"

#include <cmath>
#include <utility>

#include "regrasp/base/check.h"

namespace regrasp::reach {
namespace {

bool AllFinite(const std::vector<double>& v) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

}  // namespace

double Sigmoid(double x) { return 1.0 / (1.0 + std::exp(-x)); }

Ctrnn::Ctrnn(CtrnnParams params) : params_(std::move(params)) {
  const int n = params_.neurons;
  REGRASP_DEMAND(n >= 1);
  REGRASP_DEMAND(params_.inputs >= 0);
  const auto size = static_cast<std::size_t>(n);
  REGRASP_DEMAND(params_.tau_s.size() == size);
  REGRASP_DEMAND(params_.bias.size() == size);
  REGRASP_DEMAND(params_.weight.size() == size * size);
  REGRASP_DEMAND(params_.input_gain.size() == static_cast<std::size_t>(params_.inputs) * size);
  for (double tau : params_.tau_s) REGRASP_DEMAND_MSG(tau > 0.0, "tau " + std::to_string(tau));
  REGRASP_DEMAND(AllFinite(params_.tau_s) && AllFinite(params_.bias) && AllFinite(params_.weight) &&
                 AllFinite(params_.input_gain));
  y_.assign(size, 0.0);
  output_.resize(size);
  drive_.resize(size);
  decay_.resize(size);
  Reset();
}

void Ctrnn::Reset() {
  const int n = params_.neurons;
  for (int i = 0; i < n; ++i) {
    y_[i] = 0.0;
    output_[i] = Sigmoid(params_.bias[i]);
  }
}

void Ctrnn::Step(double dt_s, std::span<const double> inputs) {
  REGRASP_DEMAND(dt_s > 0.0);
  REGRASP_DEMAND(inputs.size() == static_cast<std::size_t>(params_.inputs));
  const int n = params_.neurons;
  // The decay factors depend on dt only; a trial uses one dt, so they are computed once.
  if (dt_s != decay_dt_s_) {
    for (int i = 0; i < n; ++i) decay_[i] = std::exp(-dt_s / params_.tau_s[i]);
    decay_dt_s_ = dt_s;
  }
  // Drive s_i = sum_k g_ki u_k + sum_j w_ji o_j, all from the step's start (header comment).
  for (int i = 0; i < n; ++i) drive_[i] = 0.0;
  for (int k = 0; k < params_.inputs; ++k) {
    const double u = inputs[k];
    const double* g = &params_.input_gain[static_cast<std::size_t>(k) * n];
    for (int i = 0; i < n; ++i) drive_[i] += g[i] * u;
  }
  for (int j = 0; j < n; ++j) {
    const double o = output_[j];
    const double* w = &params_.weight[static_cast<std::size_t>(j) * n];
    for (int i = 0; i < n; ++i) drive_[i] += w[i] * o;
  }
  for (int i = 0; i < n; ++i) {
    y_[i] = drive_[i] + (y_[i] - drive_[i]) * decay_[i];
    output_[i] = Sigmoid(y_[i] + params_.bias[i]);
  }
}

double Ctrnn::Output(int i) const {
  REGRASP_DEMAND(i >= 0 && i < params_.neurons);
  return output_[i];
}

std::span<const double> Ctrnn::State() const { return y_; }

const CtrnnParams& Ctrnn::params() const { return params_; }

}  // namespace regrasp::reach
