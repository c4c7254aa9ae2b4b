// plan.json (formats/plan_file.h, ParsePlanJson: `regrasp replay`'s reader), read for
// scenes/heptagon.yaml. Property: a plan that reads is written (PlanJson must not throw: the
// reader refuses what the writer calls a bug), that text reads back, and writes the same text.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_target.h"
#include "regrasp/formats/plan_file.h"
#include "seed_plans.h"

namespace regrasp::fuzz {

TargetInfo Target() {
  TargetInfo t{"plan_json", InputKind::kText, {}};
  for (const planner::Plan& plan : SeedPlans()) t.seeds.push_back(formats::PlanJson(plan));
  return t;
}

}  // namespace regrasp::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace regrasp;
  const planner::Scene& scene = fuzz::SeedScene();
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  planner::Plan plan;
  if (!fuzz::AcceptsOrRejects("ParsePlanJson",
                              [&] { plan = formats::ParsePlanJson(text, "fuzz.json", scene); }))
    return 0;
  fuzz::NoteAccepted();
  std::string written;
  fuzz::MustNotThrow("PlanJson of a plan ParsePlanJson read",
                     [&] { written = formats::PlanJson(plan); });
  planner::Plan again;
  fuzz::MustNotThrow("ParsePlanJson of PlanJson's text",
                     [&] { again = formats::ParsePlanJson(written, "written.json", scene); });
  std::string rewritten;
  fuzz::MustNotThrow("PlanJson of the plan read back",
                     [&] { rewritten = formats::PlanJson(again); });
  if (rewritten != written)
    fuzz::Finding("the plan read back from PlanJson's text writes different text");
  return 0;
}
