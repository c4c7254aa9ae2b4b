// The reconfigurability atlas (atlas.h): cell scenes, and the matrix built from batch rows.
#include "regrasp/app/atlas.h"

#include <array>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <system_error>
#include <utility>

#include "batch_internal.h"
#include "regrasp/base/check.h"
#include "regrasp/base/files.h"
#include "regrasp/formats/scene_writer.h"

namespace regrasp::app {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

constexpr std::size_t kMaxSceneNameLength = 100;  // scene_file.cc's limit for `name`
constexpr std::string_view kAtlasFormat = "regrasp.atlas/1";
constexpr std::string_view kSame = "same";

// The matrix symbol of a cell (AtlasText's legend).
std::string Symbol(const AtlasCell& c) {
  if (!c.status) return ".";
  switch (*c.status) {
    case BatchStatus::kFound:
      return c.cf_transitions ? std::to_string(*c.cf_transitions) : "?";
    case BatchStatus::kExhausted:
      return "x";
    case BatchStatus::kBudget:
      return "b";
    case BatchStatus::kInvalid:
      return "!";
    case BatchStatus::kCrashed:
      return "c";
    case BatchStatus::kTimeout:
      return "t";
  }
  return "?";
}

// A cell's status as written: the batch status name, "same" on the diagonal.
std::string StatusName(const AtlasCell& c) {
  return c.status ? std::string(ToString(*c.status)) : std::string(kSame);
}

// A cell's columns, in the order of atlas.csv and of its object in atlas.json.
internal::Columns CellColumns(const AtlasCell& c) {
  internal::Columns columns = {{"start_edge", c.start_edge},
                               {"goal_edge", c.goal_edge},
                               {"scene", c.scene},
                               {"status", StatusName(c)}};
  internal::AddOutcomeColumns(columns, c);
  return columns;
}

}  // namespace

std::string AtlasCellName(std::string_view scene_name, int start_edge, int goal_edge) {
  return std::string(scene_name) + "-e" + std::to_string(start_edge) + "-to-e" +
         std::to_string(goal_edge);
}

std::vector<planner::Scene> AtlasScenes(const planner::Scene& scene) {
  const int n = static_cast<int>(scene.object.size());
  REGRASP_DEMAND(n >= 3);
  // The longest name has the two largest edge numbers.
  const std::string longest = AtlasCellName(scene.name, n - 1, n - 2);
  if (longest.size() > kMaxSceneNameLength) {
    throw base::InputError("name: '" + scene.name + "' is too long for the atlas' cell names ('" +
                           longest + "' has " + std::to_string(longest.size()) +
                           " characters, at most " + std::to_string(kMaxSceneNameLength) +
                           "); shorten the scene's name");
  }
  std::vector<planner::Scene> out;
  out.reserve(static_cast<std::size_t>(n) * static_cast<std::size_t>(n - 1));
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      if (i == j) continue;
      planner::Scene cell = scene;
      cell.name = AtlasCellName(scene.name, i, j);
      cell.start.palm_edge = i;
      cell.goal.palm_edge = j;
      cell.description = "regrasp atlas of " + scene.name + ": edge " + std::to_string(i) +
                         " on the palm at the start, edge " + std::to_string(j) + " at the goal";
      out.push_back(std::move(cell));
    }
  }
  return out;
}

std::vector<fs::path> WriteAtlasScenes(const planner::Scene& scene, const fs::path& scenes_dir) {
  if (const std::string problem = base::MakeOutputDirectory(scenes_dir); !problem.empty())
    throw base::InputError(scenes_dir.string() + ": " + problem);
  std::error_code ec;
  std::vector<fs::path> files;
  for (const planner::Scene& cell : AtlasScenes(scene)) {
    const fs::path file = scenes_dir / (cell.name + ".yaml");
    const std::string text = formats::SceneYaml(cell);
    bool same = false;
    if (fs::is_regular_file(file, ec)) {
      try {
        same = base::ReadFile(file) == text;
      } catch (const base::InputError&) {
        same = false;  // unreadable: written again below, which reports the reason if it fails
      }
    }
    if (!same) base::WriteFileAtomically(file, text);
    files.push_back(file);
  }
  return files;
}

Atlas MakeAtlas(const planner::Scene& scene, std::string scene_file,
                const std::vector<BatchRow>& rows, std::string engine_version) {
  Atlas atlas;
  atlas.scene = scene.name;
  atlas.scene_file = std::move(scene_file);
  atlas.edges = static_cast<int>(scene.object.size());
  atlas.engine_version = std::move(engine_version);
  const int n = atlas.edges;
  REGRASP_DEMAND_MSG(
      rows.size() == static_cast<std::size_t>(n) * static_cast<std::size_t>(n - 1),
      "atlas: " + std::to_string(rows.size()) + " rows for " + std::to_string(n) + " edges");
  int k = 0;  // the row of the next off-diagonal cell
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      AtlasCell cell;
      cell.start_edge = i;
      cell.goal_edge = j;
      if (i != j) {
        const BatchRow& r = rows[static_cast<std::size_t>(k)];
        REGRASP_DEMAND_MSG(r.index == k && r.scene == AtlasCellName(scene.name, i, j),
                           "atlas: row " + std::to_string(k) + " is scene " + r.scene);
        ++k;
        cell.scene = r.scene;
        cell.status = r.status;
        static_cast<BatchOutcome&>(cell) = r;
      }
      atlas.cells.push_back(std::move(cell));
    }
  }
  return atlas;
}

std::string AtlasJson(const Atlas& atlas) {
  ordered_json cells = ordered_json::array();
  for (const AtlasCell& c : atlas.cells) cells.push_back(internal::JsonObject(CellColumns(c)));
  return internal::JsonRecord(kAtlasFormat, {{"scene", atlas.scene},
                                             {"scene_file", atlas.scene_file},
                                             {"edges", atlas.edges},
                                             {"engine_version", atlas.engine_version},
                                             {"cells", std::move(cells)}})
             .dump(2) +
         "\n";
}

std::string AtlasCsv(const Atlas& atlas) {
  std::string out =
      "start_edge,goal_edge,scene,status,message,cf_transitions,nodes_start_tree,nodes_goal_tree,"
      "steps,wall_time_s\n";
  for (const AtlasCell& c : atlas.cells) out += internal::CsvLineOf(CellColumns(c));
  return out;
}

std::string AtlasText(const Atlas& atlas) {
  const int n = atlas.edges;
  std::size_t width = 3;  // "e11" and symbols such as "17"
  for (const AtlasCell& c : atlas.cells) width = std::max(width, Symbol(c).size());
  width = std::max(width, ("e" + std::to_string(n - 1)).size());
  auto pad = [&](const std::string& s) { return std::string(width + 1 - s.size(), ' ') + s; };

  std::string out = "atlas of " + atlas.scene + " (" + std::to_string(n) +
                    " edges): rows = start edge, columns = goal edge\n";
  out += std::string(width + 3, ' ');
  for (int j = 0; j < n; ++j) out += pad("e" + std::to_string(j));
  out += "\n";
  for (int i = 0; i < n; ++i) {
    out += "  " + pad("e" + std::to_string(i));
    for (int j = 0; j < n; ++j)
      out += pad(Symbol(atlas.cells[static_cast<std::size_t>(i * n + j)]));
    out += "\n";
  }
  out +=
      "number: found, with that many CF transitions; x exhausted, b budget, ! invalid, c crashed, "
      "t timeout, . same edge\n";
  std::string counts;
  for (int k = 0; k < kBatchStatusCount; ++k) {
    const auto status = static_cast<BatchStatus>(k);
    int count = 0;
    for (const AtlasCell& c : atlas.cells) count += c.status == status ? 1 : 0;
    counts +=
        (counts.empty() ? "" : ", ") + std::string(ToString(status)) + " " + std::to_string(count);
  }
  out += counts + " (of " + std::to_string(n * (n - 1)) + " ordered pairs)\n";
  return out;
}

void WriteAtlasFiles(const Atlas& atlas, const fs::path& out_dir) {
  if (const std::string problem = base::MakeOutputDirectory(out_dir); !problem.empty())
    throw base::InputError("--out " + out_dir.string() + ": " + problem);
  base::WriteFileAtomically(out_dir / "atlas.json", AtlasJson(atlas));
  base::WriteFileAtomically(out_dir / "atlas.csv", AtlasCsv(atlas));
}

}  // namespace regrasp::app
