// regrasp.evo_progress_t bytes, decoded by bus::DecodeEvolveProgress (bus/evolve_messages.h),
// which promises never to throw. Property: a message it decodes re-encodes, field for field, to
// the same bytes.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "message_fuzz.h"
#include "regrasp/bus/evolve_messages.h"
#include "regrasp/evo_progress_t.hpp"

namespace regrasp::fuzz {

TargetInfo Target() {
  bus::InMemoryBus memory;
  const std::string methods[] = {"microbial", "cma-es"};
  for (int i = 0; i < 2; ++i) {
    bus::EvolveRunInfo info;
    info.experiment = i == 0 ? "reach-ucu" : "reach-fsb";
    info.variant = i == 0 ? reach::Variant::kUcu : reach::Variant::kFsb;
    info.method = i == 0 ? reach::SearchMethod::kMicrobial : reach::SearchMethod::kCmaEs;
    info.seed = i == 0 ? 1 : 18446744073709551615ULL;
    info.tournaments_total = 4000;
    bus::EvolveProgressPublisher pub(memory, bus::Channels{}, info);
    pub.Epoch({0, 40, 80, 0.5, 0.25, -0.125}, 1700000000000000);
    pub.Epoch({7, 320, 640, 0.9, 0.5, 0.0}, 1700000000000001);
  }
  TargetInfo t{"evo_progress", InputKind::kBinary, {}};
  for (const bus::BusMessage& m : memory.messages())
    t.seeds.emplace_back(m.bytes.begin(), m.bytes.end());
  return t;
}

}  // namespace regrasp::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace regrasp;
  const std::vector<std::uint8_t> bytes = fuzz::Bytes(data, size);
  std::optional<bus::EvolveProgress> p;
  fuzz::MustNotThrow("DecodeEvolveProgress", [&] { p = bus::DecodeEvolveProgress(bytes); });
  if (!p) return 0;
  fuzz::NoteAccepted();
  ::regrasp::evo_progress_t m{};
  m.utime = p->utime;
  m.run_id = p->run_id;
  m.experiment = p->info.experiment;
  m.variant = std::string(reach::VariantName(p->info.variant));
  m.method = std::string(reach::SearchMethodName(p->info.method));
  m.seed = static_cast<std::int64_t>(p->info.seed);
  m.epoch = p->stats.epoch;
  m.tournaments = p->stats.tournaments;
  m.tournaments_total = p->info.tournaments_total;
  m.evaluations = p->stats.evaluations;
  m.best = p->stats.best;
  m.mean = p->stats.mean;
  m.worst = p->stats.worst;
  std::vector<std::uint8_t> again;
  fuzz::MustNotThrow("EncodeLcm of a decoded evo_progress_t", [&] { again = bus::EncodeLcm(m); });
  if (again != bytes) fuzz::Finding("a decoded evo_progress_t re-encodes to other bytes");
  return 0;
}
