// regrasp gen-scenes: seeded random scene corpora (planner/random_scene.h, docs/corpus.md).
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "commands.h"
#include "regrasp/base/check.h"
#include "regrasp/base/files.h"
#include "regrasp/formats/scene_file.h"
#include "regrasp/formats/scene_writer.h"
#include "regrasp/planner/random_scene.h"

namespace {

constexpr std::uint64_t kMaxCount = 100000;
constexpr int kMinSides = 3;
constexpr int kMaxSides = 64;
constexpr std::uint64_t kMaxNodes = 10000000;

struct GenerateOptions {
  std::string count;
  std::string seed;
  std::string out_dir;
  std::string sides = "3-16";
  std::string hand_scene;
  std::string max_nodes;
  bool force = false;
};

// "A-B" or "A", 3 <= A <= B <= 64.
std::pair<int, int> ParseSides(const std::string& text) {
  auto fail = [&]() -> std::pair<int, int> {
    throw regrasp::base::InputError("--sides: expected A-B with " + std::to_string(kMinSides) +
                                    " <= A <= B <= " + std::to_string(kMaxSides) +
                                    " (e.g. 3-16, or 7 for 7-7), got '" + text + "'");
  };
  const std::size_t dash = text.find('-');
  std::uint64_t a = 0;
  std::uint64_t b = 0;
  if (dash == std::string::npos) {
    if (!regrasp::cli::ParseDecimalU64(text, a)) return fail();
    b = a;
  } else if (!regrasp::cli::ParseDecimalU64(text.substr(0, dash), a) ||
             !regrasp::cli::ParseDecimalU64(text.substr(dash + 1), b)) {
    return fail();
  }
  if (a < kMinSides || a > b || b > kMaxSides) return fail();
  return {static_cast<int>(a), static_cast<int>(b)};
}

int RunGenerate(const GenerateOptions& o) {
  const std::uint64_t count = regrasp::cli::DecimalU64Value(o.count);
  const std::uint64_t seed = regrasp::cli::DecimalU64Value(o.seed);
  const auto [min_sides, max_sides] = ParseSides(o.sides);
  regrasp::planner::RandomSceneOptions options;
  options.min_sides = min_sides;
  options.max_sides = max_sides;
  if (!o.hand_scene.empty()) {
    // The scene's hand, gravity and planner block (its max_nodes too, unless --max-nodes).
    const regrasp::planner::Scene base = regrasp::formats::LoadSceneFile(o.hand_scene);
    options.hand = base.hand;
    options.g_ext_W = base.g_ext_W;
    options.planner = base.planner;
    options.hand_source =
        "hand, gravity and planner of " + std::filesystem::path(o.hand_scene).filename().string();
  }
  if (!o.max_nodes.empty()) {
    options.planner.max_nodes = static_cast<int>(regrasp::cli::DecimalU64Value(o.max_nodes));
  }

  const std::filesystem::path out(o.out_dir);
  if (o.out_dir.empty()) throw regrasp::base::InputError("--out: empty directory name");
  std::error_code ec;
  if (std::filesystem::exists(out, ec) && !std::filesystem::is_directory(out, ec)) {
    throw regrasp::base::InputError("--out " + o.out_dir + ": exists and is not a directory");
  }
  // Refuse before writing anything, so that a refused run leaves the directory as it was.
  std::vector<std::filesystem::path> paths;
  paths.reserve(count);
  std::uint64_t existing = 0;
  std::filesystem::path first_existing;
  for (std::uint64_t k = 0; k < count; ++k) {
    paths.push_back(out / (regrasp::planner::RandomSceneName(seed, k) + ".yaml"));
    if (std::filesystem::exists(paths.back(), ec)) {
      if (existing++ == 0) first_existing = paths.back();
    }
  }
  if (existing > 0 && !o.force) {
    throw regrasp::base::InputError(
        "--out " + o.out_dir + ": " + first_existing.string() + " exists" +
        (existing > 1 ? " (and " + std::to_string(existing - 1) + " more of the scenes)" : "") +
        "; pass --force to overwrite");
  }
  if (const std::string problem = regrasp::base::MakeOutputDirectory(out); !problem.empty())
    throw regrasp::base::InputError("--out " + o.out_dir + ": " + problem);
  regrasp::base::RemoveStaleTemporaries(out);

  for (std::uint64_t k = 0; k < count; ++k) {
    regrasp::formats::WriteSceneFile(regrasp::planner::RandomScene(options, seed, k), paths[k],
                                     o.force);
  }
  std::cout << "wrote " << count << (count == 1 ? " scene" : " scenes") << " to " << o.out_dir
            << " (seed " << seed << ", " << min_sides << " to " << max_sides
            << " vertices, max_nodes " << options.planner.max_nodes << ", generator version "
            << regrasp::planner::kRandomSceneVersion << ")\n";
  return regrasp::cli::kExitOk;
}

}  // namespace

namespace regrasp::cli {

void AddGenerateCommands(CLI::App& app, Commands& out) {
  auto o = std::make_shared<GenerateOptions>();
  CLI::App* gen = app.add_subcommand(
      "gen-scenes",
      "Write a seeded corpus of random convex objects in the thesis hand as scene files "
      "OUT/gen-<seed>-<k>.yaml (docs/corpus.md); scene k depends only on the seed, k, --sides "
      "and the hand");
  gen->add_option("--count", o->count, "Number of scenes, 1 to 100000")
      ->required()
      ->check(regrasp::cli::DecimalU64(1, kMaxCount));
  gen->add_option("--seed", o->seed, "Seed of the corpus (an unsigned 64-bit integer)")
      ->required()
      ->check(regrasp::cli::DecimalU64());
  gen->add_option("--out", o->out_dir, "Output directory (created if missing)")->required();
  gen->add_option("--sides", o->sides, "Vertex count range A-B, 3 <= A <= B <= 64 (or one count)")
      ->capture_default_str();
  gen->add_option("--hand", o->hand_scene,
                  "Take the hand, gravity and planner block from this scene file (default: the "
                  "thesis hand, gravity [0, -1], thesis planner values)");
  gen->add_option("--max-nodes", o->max_nodes,
                  "Planner node budget per tree written into every scene (default " +
                      std::to_string(regrasp::planner::kRandomSceneMaxNodes) +
                      "; with --hand, that scene's)")
      ->check([check = regrasp::cli::DecimalU64(1, kMaxNodes)](const std::string& text) {
        return text.empty() ? std::string() : check(text);  // --max-nodes '': the default
      });
  gen->add_flag("--force", o->force, "Overwrite existing scene files of the same names");
  out.push_back({gen, [o] { return RunGenerate(*o); }});
}

}  // namespace regrasp::cli
