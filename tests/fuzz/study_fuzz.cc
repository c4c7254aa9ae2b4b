// Study files (formats/experiment_file.h, ParseStudy): YAML text -> StudyDef; the experiments are
// only named, nothing is read from disk. Property: what parses has 1 to 64 distinct experiment
// paths under the base directory's lexical normal form, a seed count in [1, 1000] whose last seed
// fits 64 bits, and at least one re-test target.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <set>
#include <string>
#include <string_view>

#include "fuzz_target.h"
#include "regrasp/formats/experiment_file.h"

namespace regrasp::fuzz {

TargetInfo Target() {
  TargetInfo t{"study", InputKind::kText, {SourceFile("scenes/reach-study.yaml")}};
  t.seeds.push_back(
      "format: regrasp.study/1\nname: s\nexperiments: [a.yaml, /abs/b.yaml, ../c/d.yaml]\n"
      "seeds: {count: 3, first: 18446744073709551613}\ntournaments: 10\n"
      "methods: [microbial, cma-es]\nretest_targets: 5\n");
  return t;
}

}  // namespace regrasp::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace regrasp;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  formats::StudyDef s;
  if (!fuzz::AcceptsOrRejects("ParseStudy",
                              [&] { s = formats::ParseStudy(text, "fuzz.yaml", "/fuzz/base"); }))
    return 0;
  fuzz::NoteAccepted();
  if (s.experiments.empty() || s.experiments.size() > 64)
    fuzz::Finding("ParseStudy accepted " + std::to_string(s.experiments.size()) + " experiments");
  std::set<std::filesystem::path> seen;
  for (const std::filesystem::path& p : s.experiments)
    if (!seen.insert(p.lexically_normal()).second)
      fuzz::Finding("ParseStudy accepted the experiment " + p.string() + " twice");
  if (s.seed_count < 1 || s.seed_count > 1000 ||
      s.first_seed >
          std::numeric_limits<std::uint64_t>::max() - static_cast<std::uint64_t>(s.seed_count - 1))
    fuzz::Finding("ParseStudy accepted seeds {count: " + std::to_string(s.seed_count) +
                  ", first: " + std::to_string(s.first_seed) + "}");
  if (s.retest_targets < 1) fuzz::Finding("ParseStudy accepted retest_targets < 1");
  return 0;
}
