// The reaching experiment's broadcast: one regrasp.evo_progress_t (lcmtypes/regrasp/
// evo_progress_t.lcm) per epoch of `regrasp evolve`, on channel REGRASP_EVO_PROGRESS
// (bus::Channels::EvoProgress, bus.h, with its optional suffix). `regrasp evolve` publishes into
// DIR/evolve.lcmlog always and on LCM with --lcm-url; regrasp-plot and any LCM subscriber can
// follow a run live.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "regrasp/bus/bus.h"
#include "regrasp/reach/experiment.h"
#include "regrasp/reach/search.h"

namespace regrasp::bus {

/// What every progress message of one run carries besides the epoch's numbers.
struct EvolveRunInfo {
  std::string experiment;  // ExperimentDef::name
  reach::Variant variant = reach::Variant::kUcu;
  reach::SearchMethod method = reach::SearchMethod::kMicrobial;
  std::uint64_t seed = 0;
  std::int64_t tournaments_total = 0;
  /// "<experiment>-seed-<seed>".
  std::string RunId() const { return experiment + "-seed-" + std::to_string(seed); }
};

/// One decoded progress message.
struct EvolveProgress {
  std::int64_t utime = 0;
  std::string run_id;
  EvolveRunInfo info;
  reach::EpochStats stats;
};

class EvolveProgressPublisher {
 public:
  EvolveProgressPublisher(MessagePublisher& bus, Channels channels, EvolveRunInfo info);
  /// Publishes evo_progress_t for `stats`, stamped `utime` (microseconds since the Unix epoch;
  /// default: now). Fitness values must be finite (REGRASP_DEMAND).
  void Epoch(const reach::EpochStats& stats, std::optional<std::int64_t> utime = std::nullopt);
  int published() const { return published_; }
  const std::string& channel() const { return channel_; }

 private:
  MessagePublisher& bus_;
  std::string channel_;
  EvolveRunInfo info_;
  int published_ = 0;
};

/// Decodes evo_progress_t bytes; nullopt when they are not exactly one such message or hold an
/// unknown variant or method (never throws: a bad sender cannot stop a subscriber).
std::optional<EvolveProgress> DecodeEvolveProgress(const std::vector<std::uint8_t>& bytes);

}  // namespace regrasp::bus
