// CMA-ES as in Hansen, "The CMA Evolution Strategy: A Tutorial" (arXiv:1604.00772): the
// (mu/mu_W, lambda)-CMA-ES with cumulative step-size adaptation, rank-one and rank-mu covariance
// updates and the default strategy parameters of its Table 1 (positive weights only), maximising
// the fitness. The search runs on R^n, unbounded; a candidate x is evaluated at Reflect01(x), so
// the [0, 1] box of the genes is handled without changing the distribution's update.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <deque>
#include <numeric>
#include <utility>
#include <vector>

#include "regrasp/base/check.h"
#include "regrasp/base/random.h"
#include "regrasp/reach/search.h"
#include "search_internal.h"

namespace regrasp::reach {
namespace internal {

double Reflect01(double x) {
  REGRASP_DEMAND(std::isfinite(x));
  // The folding is even (mirror at 0) with period 2; fmod is exact, so is the result for r <= 1.
  const double r = std::fmod(std::fabs(x), 2.0);  // in [0, 2)
  return r > 1.0 ? 2.0 - r : r;
}

CmaEsParameters DefaultCmaEsParameters(int n) {
  REGRASP_DEMAND(n >= 1);
  const double dn = n;
  CmaEsParameters p;
  p.lambda = 4 + static_cast<int>(std::floor(3.0 * std::log(dn)));
  p.mu = p.lambda / 2;
  double sum = 0.0;
  for (int i = 1; i <= p.mu; ++i) {
    p.weights.push_back(std::log((p.lambda + 1) / 2.0) - std::log(static_cast<double>(i)));
    sum += p.weights.back();
  }
  double sum_sq = 0.0;
  for (double& w : p.weights) {
    w /= sum;
    sum_sq += w * w;
  }
  p.mu_eff = 1.0 / sum_sq;  // the weights sum to 1
  p.c_sigma = (p.mu_eff + 2.0) / (dn + p.mu_eff + 5.0);
  p.d_sigma = 1.0 + 2.0 * std::max(0.0, std::sqrt((p.mu_eff - 1.0) / (dn + 1.0)) - 1.0) + p.c_sigma;
  p.c_c = (4.0 + p.mu_eff / dn) / (dn + 4.0 + 2.0 * p.mu_eff / dn);
  constexpr double kAlphaCov = 2.0;
  p.c_1 = kAlphaCov / ((dn + 1.3) * (dn + 1.3) + p.mu_eff);
  p.c_mu = std::min(1.0 - p.c_1, kAlphaCov * (p.mu_eff - 2.0 + 1.0 / p.mu_eff) /
                                     ((dn + 2.0) * (dn + 2.0) + kAlphaCov * p.mu_eff / 2.0));
  p.chi_n = std::sqrt(dn) * (1.0 - 1.0 / (4.0 * dn) + 1.0 / (21.0 * dn * dn));
  return p;
}

}  // namespace internal

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// The distribution N(m, sigma^2 C) and its evolution paths (the tutorial's notation), with C's
// eigendecomposition C = B diag(d^2) B^T refreshed lazily.
class CmaEs {
 public:
  CmaEs(int n, internal::CmaEsParameters params)
      : n_(n),
        p_(std::move(params)),
        mean_(VectorXd::Constant(n, 0.5)),
        c_(MatrixXd::Identity(n, n)),
        b_(MatrixXd::Identity(n, n)),
        d_(VectorXd::Ones(n)),
        inv_sqrt_c_(MatrixXd::Identity(n, n)),
        p_sigma_(VectorXd::Zero(n)),
        p_c_(VectorXd::Zero(n)) {}

  const internal::CmaEsParameters& params() const { return p_; }
  const VectorXd& mean() const { return mean_; }

  // y = B D z with z ~ N(0, I) drawn from rng (n normals in coordinate order); the candidate is
  // x = m + sigma y.
  VectorXd SampleStep(base::Rng& rng) const {
    VectorXd z(n_);
    for (int i = 0; i < n_; ++i) z[i] = rng.Normal();
    return b_ * d_.cwiseProduct(z);
  }
  VectorXd Candidate(const VectorXd& y) const { return mean_ + sigma_ * y; }

  // One generation's update from the lambda steps y_i and their fitness (maximised).
  void Update(const std::vector<VectorXd>& y, const std::vector<double>& fitness) {
    const int lambda = p_.lambda;
    REGRASP_DEMAND(static_cast<int>(y.size()) == lambda &&
                   static_cast<int>(fitness.size()) == lambda);
    std::vector<int> rank(lambda);
    std::iota(rank.begin(), rank.end(), 0);
    // Best first; a stable sort breaks ties by sampling order, so the ranking is deterministic.
    std::stable_sort(rank.begin(), rank.end(),
                     [&](int a, int b) { return fitness[a] > fitness[b]; });
    VectorXd y_w = VectorXd::Zero(n_);
    for (int i = 0; i < p_.mu; ++i) y_w += p_.weights[i] * y[rank[i]];

    mean_ += sigma_ * y_w;  // c_m = 1
    ++generation_;
    p_sigma_ = (1.0 - p_.c_sigma) * p_sigma_ +
               std::sqrt(p_.c_sigma * (2.0 - p_.c_sigma) * p_.mu_eff) * (inv_sqrt_c_ * y_w);
    const double p_sigma_norm = p_sigma_.norm();
    // h_sigma stalls the rank-one update while p_sigma is long (sigma is growing fast).
    const double bias = std::sqrt(1.0 - std::pow(1.0 - p_.c_sigma, 2.0 * generation_));
    const bool h_sigma = p_sigma_norm / bias < (1.4 + 2.0 / (n_ + 1.0)) * p_.chi_n;
    p_c_ = (1.0 - p_.c_c) * p_c_;
    if (h_sigma) p_c_ += std::sqrt(p_.c_c * (2.0 - p_.c_c) * p_.mu_eff) * y_w;
    const double delta_h = h_sigma ? 0.0 : p_.c_c * (2.0 - p_.c_c);

    MatrixXd rank_mu = MatrixXd::Zero(n_, n_);
    for (int i = 0; i < p_.mu; ++i) {
      const VectorXd& yi = y[rank[i]];
      rank_mu.noalias() += p_.weights[i] * (yi * yi.transpose());
    }
    // The weights sum to 1, so the old C keeps the factor 1 - c_1 - c_mu (+ c_1 delta(h_sigma)).
    c_ = (1.0 + p_.c_1 * delta_h - p_.c_1 - p_.c_mu) * c_ + p_.c_1 * (p_c_ * p_c_.transpose()) +
         p_.c_mu * rank_mu;
    sigma_ *= std::exp(p_.c_sigma / p_.d_sigma * (p_sigma_norm / p_.chi_n - 1.0));
    REGRASP_DEMAND(std::isfinite(sigma_) && sigma_ > 0.0);

    // The tutorial's lazy update: decompose C again once c_1 + c_mu has changed it by about a
    // tenth of its own learning time, to keep the O(n^3) work at O(n^2) per sample.
    evaluations_since_decomposition_ += lambda;
    if (evaluations_since_decomposition_ > lambda / (p_.c_1 + p_.c_mu) / n_ / 10.0) {
      Decompose();
    }
  }

 private:
  void Decompose() {
    evaluations_since_decomposition_ = 0;
    c_ = 0.5 * (c_ + c_.transpose());  // keep C symmetric against rounding
    const Eigen::SelfAdjointEigenSolver<MatrixXd> eigen(c_);
    REGRASP_DEMAND(eigen.info() == Eigen::Success);
    b_ = eigen.eigenvectors();
    // Rounding can leave a tiny or negative eigenvalue on a nearly singular C; floor them at
    // 1e-20 of the largest so C^(-1/2) stays finite (never reached on the functions tested).
    const double floor = 1e-20 * std::max(eigen.eigenvalues().maxCoeff(), 1e-300);
    d_ = eigen.eigenvalues().cwiseMax(floor).cwiseSqrt();
    inv_sqrt_c_ = b_ * d_.cwiseInverse().asDiagonal() * b_.transpose();
  }

  int n_;
  internal::CmaEsParameters p_;
  VectorXd mean_;
  double sigma_ = 0.3;
  MatrixXd c_, b_;
  VectorXd d_;
  MatrixXd inv_sqrt_c_;
  VectorXd p_sigma_, p_c_;
  int generation_ = 0;
  double evaluations_since_decomposition_ = 0;
};

std::vector<double> Reflected(const VectorXd& x) {
  std::vector<double> genes(static_cast<std::size_t>(x.size()));
  for (int i = 0; i < x.size(); ++i) genes[i] = internal::Reflect01(x[i]);
  return genes;
}

}  // namespace

EvolveResult RunCmaEs(const SearchDef& search, int genes, const FitnessFn& fitness,
                      const FitnessFn& validate, const EvolveOptions& options) {
  const std::int64_t tournaments = options.tournaments.value_or(search.tournaments);
  internal::CheckSearchInputs(search, genes, tournaments, options);
  CmaEs es(genes, internal::DefaultCmaEsParameters(genes));
  const int lambda = es.params().lambda;
  // The GA's evaluations exactly: whole generations of lambda, then one last generation of the
  // remainder, evaluated (it can still supply the best genotype) but not used for an update.
  const std::int64_t budget = internal::GaEvaluations(search, tournaments);
  // An epoch closes once the evaluations reach the next multiple of a GA epoch's (2 x population,
  // population tournaments), so epochs line up with the GA's in evaluations to within one
  // generation.
  const std::int64_t epoch_evaluations = 2 * static_cast<std::int64_t>(search.population);

  base::Rng rng(options.seed);  // the samples, in generation order, on this thread
  EvolveResult result;
  std::vector<double> values;  // the current generation's fitness
  auto close_epoch = [&] {     // stats over the current generation
    EpochStats stats;
    stats.epoch = static_cast<int>(result.epochs.size());
    stats.evaluations = result.evaluations;
    stats.tournaments = result.evaluations / 2;  // the GA's tournaments for these evaluations
    stats.best = *std::max_element(values.begin(), values.end());
    stats.worst = *std::min_element(values.begin(), values.end());
    stats.mean = std::accumulate(values.begin(), values.end(), 0.0) / values.size();
    internal::RecordEpoch(stats, options, result);
  };
  // Best candidate of each of the last population - 1 generations, for the validation.
  std::deque<std::vector<double>> recent_best;
  for (std::int64_t generation = 0; result.evaluations < budget; ++generation) {
    if (internal::CancelRequested(options, result)) break;
    const int count = static_cast<int>(std::min<std::int64_t>(lambda, budget - result.evaluations));
    std::vector<VectorXd> steps;
    std::vector<std::vector<double>> candidates;
    for (int i = 0; i < count; ++i) {
      steps.push_back(es.SampleStep(rng));
      candidates.push_back(Reflected(es.Candidate(steps.back())));
    }
    // The whole generation is evaluated on the targets of stream `generation`.
    values = internal::ParallelMap(options.jobs, count, [&](int i, int worker) {
      return fitness(candidates[i], static_cast<std::uint64_t>(generation), worker);
    });
    for (double v : values) REGRASP_DEMAND(!std::isnan(v));
    result.evaluations += count;
    if (count == lambda) es.Update(steps, values);

    const auto best = std::max_element(values.begin(), values.end());  // first of equals
    recent_best.push_back(candidates[best - values.begin()]);
    if (static_cast<int>(recent_best.size()) > search.population - 1) recent_best.pop_front();

    const std::int64_t next_boundary =
        (static_cast<std::int64_t>(result.epochs.size()) + 1) * epoch_evaluations;
    if (result.evaluations >= next_boundary || result.evaluations == budget) close_epoch();
  }
  // Cancelled part-way through an epoch: its generations so far make a last, short epoch.
  const std::int64_t closed = result.epochs.empty() ? 0 : result.epochs.back().evaluations;
  if (result.evaluations > closed) close_epoch();

  std::vector<std::vector<double>> finalists{Reflected(es.mean())};
  finalists.insert(finalists.end(), recent_best.begin(), recent_best.end());
  internal::KeepBestByValidation(finalists, validate, options.jobs, result);
  return result;
}

}  // namespace regrasp::reach
