// `regrasp compare` (compare.h): every scene planned with every method, in this process, and the
// results as CSV and Markdown.
#include "regrasp/app/compare.h"

#include <cstdio>
#include <optional>
#include <set>
#include <string>
#include <system_error>
#include <utility>

#include "regrasp/base/check.h"
#include "regrasp/base/files.h"
#include "regrasp/base/number_text.h"
#include "regrasp/base/text.h"
#include "regrasp/formats/csv.h"
#include "regrasp/formats/scene_file.h"
#include "regrasp/geometry/pose2.h"
#include "regrasp/planner/planner.h"

namespace regrasp::app {
namespace {

namespace fs = std::filesystem;

std::string Fixed2(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

bool Found(const CompareCell& c) { return c.status == planner::PlanStatus::kFound; }

// A Markdown table cell: `|` would end the cell, a line break the row.
std::string MarkdownCell(std::string_view text) {
  std::string out;
  for (const char ch : text) {
    if (ch == '|') {
      out += "\\|";
    } else if (ch == '\n' || ch == '\r') {
      out += ' ';
    } else {
      out += ch;
    }
  }
  return out;
}

}  // namespace

std::vector<planner::PlannerMethod> ParseMethodList(std::string_view text) {
  const std::string shown = "--methods " + base::OneLine(std::string(text));
  std::vector<planner::PlannerMethod> methods;
  std::set<planner::PlannerMethod> seen;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    const std::string_view word =
        text.substr(start, comma == std::string_view::npos ? text.npos : comma - start);
    if (word.empty()) {
      throw base::InputError(shown +
                             ": expected a comma-separated list of methods (thesis, contact), e.g. "
                             "--methods thesis,contact");
    }
    const std::optional<planner::PlannerMethod> method = formats::ParsePlannerMethod(word);
    if (!method) {
      throw base::InputError(shown + ": unknown method '" + base::OneLine(std::string(word)) +
                             "' (expected thesis or contact)");
    }
    if (!seen.insert(*method).second) {
      throw base::InputError(shown + ": method '" + std::string(word) + "' listed twice");
    }
    methods.push_back(*method);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return methods;
}

Comparison CompareScenes(const std::vector<fs::path>& files,
                         const std::vector<planner::PlannerMethod>& methods,
                         const CompareProgress& on_plan) {
  if (files.empty()) throw base::InputError("compare: no scene files given");
  if (methods.empty()) throw base::InputError("compare: no planner methods given");
  // Every file first: a bad one is reported before any planning time is spent.
  std::vector<planner::Scene> scenes;
  scenes.reserve(files.size());
  for (const fs::path& file : files) scenes.push_back(formats::LoadSceneFile(file));

  Comparison comparison;
  comparison.methods = methods;
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    CompareRow row;
    row.scene = scenes[i].name;
    row.file = files[i].string();
    for (std::size_t k = 0; k < methods.size(); ++k) {
      planner::Scene scene = scenes[i];
      scene.planner.method = methods[k];
      const planner::Plan plan = planner::PlanScene(scene);
      REGRASP_DEMAND_MSG(plan.stats.method == planner::ToString(methods[k]),
                         "the planner reports method '" + plan.stats.method + "' for a " +
                             std::string(planner::ToString(methods[k])) + " search");
      CompareCell cell;
      cell.status = plan.status;
      cell.message = plan.message;
      cell.cf_transitions = plan.stats.cf_transitions;
      cell.joint_path_rad = plan.stats.joint_path_rad;
      cell.steps = plan.stats.steps;
      cell.wall_time_s = plan.stats.wall_time_s;
      row.cells.push_back(std::move(cell));
      if (on_plan) on_plan(row, k);
    }
    comparison.rows.push_back(std::move(row));
  }
  return comparison;
}

std::string CompareCsv(const Comparison& comparison) {
  std::string out = "scene,file";
  for (const planner::PlannerMethod method : comparison.methods) {
    const std::string m(planner::ToString(method));
    for (const char* column :
         {"_status", "_cf_transitions", "_joint_path_deg", "_steps", "_wall_time_s"}) {
      out += "," + m + column;
    }
  }
  out += "\n";
  for (const CompareRow& row : comparison.rows) {
    REGRASP_DEMAND(row.cells.size() == comparison.methods.size());
    out += formats::CsvField(row.scene) + "," + formats::CsvField(row.file);
    for (const CompareCell& c : row.cells) {
      out += ",";
      out += planner::ToString(c.status);
      out += ",";
      if (Found(c)) out += std::to_string(c.cf_transitions);
      out += ",";
      if (Found(c)) out += base::ShortestDouble(geometry::RadToDeg(c.joint_path_rad));
      out += ",";
      out += std::to_string(c.steps);
      out += ",";
      out += base::ShortestDouble(c.wall_time_s);
    }
    out += "\n";
  }
  return out;
}

std::string CompareMarkdown(const Comparison& comparison) {
  const std::size_t n = comparison.methods.size();
  const auto name = [&comparison](std::size_t k) {
    return std::string(planner::ToString(comparison.methods[k]));
  };
  std::string names;
  for (std::size_t k = 0; k < n; ++k)
    names += (k == 0 ? "" : k + 1 == n ? " and " : ", ") + name(k);
  const std::size_t scenes = comparison.rows.size();
  std::string out = "# Planner methods compared\n\n";
  out += std::to_string(scenes) + " scene" + (scenes == 1 ? "" : "s") + ", each planned with " +
         names +
         " (`regrasp compare`). Per method: the status, the CF transitions and the joint-space "
         "path length of a found plan, the quasi-static steps of the search and its wall-clock "
         "time (which alone differs between runs).\n\n";
  out += "| scene |";
  std::string rule = "|---|";
  for (const planner::PlannerMethod method : comparison.methods) {
    const std::string m(planner::ToString(method));
    out += " " + m + " status | CF | path (deg) | steps | time (s) |";
    rule += "---|---:|---:|---:|---:|";
  }
  out += "\n" + rule + "\n";
  std::vector<int> found(n, 0);
  int differing = 0;
  for (const CompareRow& row : comparison.rows) {
    REGRASP_DEMAND(row.cells.size() == n);
    out += "| " + MarkdownCell(row.scene) + " |";
    for (std::size_t k = 0; k < n; ++k) {
      const CompareCell& c = row.cells[k];
      found[k] += Found(c) ? 1 : 0;
      out += " " + std::string(planner::ToString(c.status)) + " | ";
      out += (Found(c) ? std::to_string(c.cf_transitions) : "") + " | ";
      out += (Found(c) ? Fixed2(geometry::RadToDeg(c.joint_path_rad)) : "") + " | ";
      out += std::to_string(c.steps) + " | " + Fixed2(c.wall_time_s) + " |";
    }
    out += "\n";
    for (std::size_t k = 1; k < n; ++k) {
      if (row.cells[k].status != row.cells[0].status) {
        ++differing;
        break;
      }
    }
  }
  out += "\nFound:";
  for (std::size_t k = 0; k < n; ++k) {
    out += std::string(k == 0 ? " " : ", ") + name(k) + " " + std::to_string(found[k]) + " of " +
           std::to_string(scenes);
  }
  out += ".";
  if (n > 1) {
    out += " The statuses differ in " + std::to_string(differing) + " scene" +
           (differing == 1 ? "" : "s") + ".";
  }
  out += "\n";
  return out;
}

void WriteCompareFiles(const Comparison& comparison, const fs::path& out_dir) {
  const std::string csv = CompareCsv(comparison);
  const std::string md = CompareMarkdown(comparison);
  if (const std::string problem = base::MakeOutputDirectory(out_dir); !problem.empty())
    throw base::InputError("--out " + out_dir.string() + ": " + problem);
  base::WriteFileAtomically(out_dir / "compare.csv", csv);
  base::WriteFileAtomically(out_dir / "compare.md", md);
}

}  // namespace regrasp::app
