#include "regrasp/bus/evolve_messages.h"

#include <cmath>
#include <tuple>
#include <utility>

#include "regrasp/base/check.h"
#include "regrasp/bus/lcm_codec.h"
#include "regrasp/bus/plan_messages.h"
#include "regrasp/bus/wire_check.h"
#include "regrasp/evo_progress_t.hpp"

namespace regrasp::bus {
namespace {

// The epoch's numbers: evo_progress_t carries reach::EpochStats field for field (same names), so
// one copy serves the encoding and the decoding.
template <typename From, typename To>
void CopyEpochStats(const From& from, To& to) {
  std::tie(to.epoch, to.tournaments, to.evaluations, to.best, to.mean, to.worst) =
      std::tuple(from.epoch, from.tournaments, from.evaluations, from.best, from.mean, from.worst);
}

}  // namespace

EvolveProgressPublisher::EvolveProgressPublisher(MessagePublisher& bus, Channels channels,
                                                 EvolveRunInfo info)
    : bus_(bus), channel_(channels.EvoProgress()), info_(std::move(info)) {}

void EvolveProgressPublisher::Epoch(const reach::EpochStats& stats,
                                    std::optional<std::int64_t> utime) {
  REGRASP_DEMAND(std::isfinite(stats.best) && std::isfinite(stats.mean) &&
                 std::isfinite(stats.worst));
  ::regrasp::evo_progress_t m{};
  m.utime = utime ? *utime : NowUtime();
  m.run_id = info_.RunId();
  m.experiment = info_.experiment;
  m.variant = std::string(reach::VariantName(info_.variant));
  m.method = std::string(reach::SearchMethodName(info_.method));
  // LCM has no unsigned type: the seed travels bit for bit in an int64.
  m.seed = static_cast<std::int64_t>(info_.seed);
  CopyEpochStats(stats, m);
  m.tournaments_total = info_.tournaments_total;
  bus_.Publish(channel_, EncodeLcm(m), m.utime);
  ++published_;
}

std::optional<EvolveProgress> DecodeEvolveProgress(const std::vector<std::uint8_t>& bytes) {
  ::regrasp::evo_progress_t m{};
  if (!DecodeChecked(bytes, &m)) return std::nullopt;
  const auto variant = reach::ParseVariant(m.variant);
  const auto method = reach::ParseSearchMethod(m.method);
  if (!variant || !method) return std::nullopt;
  EvolveProgress p;
  p.utime = m.utime;
  p.run_id = m.run_id;
  p.info.experiment = m.experiment;
  p.info.variant = *variant;
  p.info.method = *method;
  p.info.seed = static_cast<std::uint64_t>(m.seed);
  p.info.tournaments_total = m.tournaments_total;
  CopyEpochStats(m, p.stats);
  return p;
}

}  // namespace regrasp::bus
