// Scene files (formats/scene_file.h): YAML text -> validated planner::Scene, never planned.
// Property: a scene that parses is written back (formats/scene_writer.h), the text reads back,
// and writing that scene again gives the same text (the writer's documented round trip).
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_target.h"
#include "regrasp/formats/scene_file.h"
#include "regrasp/formats/scene_writer.h"

namespace regrasp::fuzz {

TargetInfo Target() {
  TargetInfo t{"scene", InputKind::kText, {}};
  for (const char* file :
       {"scenes/dodecagon.yaml", "scenes/heptagon-contact.yaml", "scenes/heptagon-slide.yaml",
        "scenes/heptagon.yaml", "scenes/hexagon-roll.yaml", "scenes/irregular.yaml",
        "scenes/pentagon.yaml", "scenes/square.yaml", "scenes/triangle.yaml",
        "scenes/two-link.yaml", "tests/testdata/scenes/thesis_heptagon.yaml",
        "tests/testdata/scenes/unknown_key.yaml", "tests/testdata/scenes/not_yaml.yaml"})
    t.seeds.push_back(SourceFile(file));
  return t;
}

}  // namespace regrasp::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace regrasp;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  planner::Scene scene;
  if (!fuzz::AcceptsOrRejects("ParseScene",
                              [&] { scene = formats::ParseScene(text, "fuzz.yaml"); }))
    return 0;
  fuzz::NoteAccepted();
  std::string written;
  fuzz::MustNotThrow("SceneYaml of a parsed scene", [&] { written = formats::SceneYaml(scene); });
  planner::Scene again;
  fuzz::MustNotThrow("ParseScene of SceneYaml's text",
                     [&] { again = formats::ParseScene(written, "written.yaml"); });
  std::string rewritten;
  fuzz::MustNotThrow("SceneYaml of the scene read back",
                     [&] { rewritten = formats::SceneYaml(again); });
  if (rewritten != written)
    fuzz::Finding("the scene read back from SceneYaml's text writes different text:\n" + written +
                  "\n---- then ----\n" + rewritten);
  return 0;
}
