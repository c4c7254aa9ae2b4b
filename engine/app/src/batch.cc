// Scene discovery, shards, summary rows (CSV and JSON) and resume decisions for `regrasp batch`
// (batch.h). The record columns and readers shared with the atlas are in batch_records.cc,
// merging shard summaries in batch_merge.cc, the process handling in batch_runner.cc.
#include "regrasp/app/batch.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "batch_internal.h"
#include "regrasp/base/check.h"
#include "regrasp/base/files.h"
#include "regrasp/base/number_text.h"
#include "regrasp/base/sha256.h"
#include "regrasp/base/text.h"
#include "regrasp/formats/csv.h"
#include "regrasp/formats/plan_file.h"
#include "regrasp/formats/scene_file.h"

namespace regrasp::app {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

constexpr std::string_view kRowFormat = "regrasp.batch-row/1";
constexpr int kMaxShards = 100000;
constexpr std::string_view kSceneFormatFamily = "regrasp.scene/";

// ------------------------------------------------------------------------------------------
// Discovery.

// Path order component by component (std::filesystem::path's own comparison), so "a/x.yaml"
// comes before "a-b/x.yaml" as in a directory listing, not after it as in a string sort.
void SortPaths(std::vector<fs::path>& paths) {
  std::sort(paths.begin(), paths.end(), [](const fs::path& a, const fs::path& b) { return a < b; });
}

// The regrasp format a YAML file declares at its top level ("regrasp.experiment/1"), found by
// looking at its lines (no parse: this runs on every file of a directory); empty if none.
std::string DeclaredRegraspFormat(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::string line;
  for (int n = 0; n < 1000 && std::getline(in, line); ++n) {
    if (!line.starts_with("format:")) continue;
    std::string_view v = std::string_view(line).substr(7);
    while (!v.empty() &&
           (v.front() == ' ' || v.front() == '\t' || v.front() == '"' || v.front() == '\'')) {
      v.remove_prefix(1);
    }
    std::size_t end = 0;
    auto in_name = [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '/' || c == '-' ||
             c == '_';
    };
    while (end < v.size() && in_name(v[end])) ++end;
    const std::string_view format = v.substr(0, end);
    return format.starts_with("regrasp.") ? std::string(format) : "";
  }
  return "";
}

std::vector<fs::path> YamlFilesBelow(const fs::path& dir, const std::string& arg,
                                     std::vector<fs::path>* not_scenes) {
  std::vector<fs::path> relative;
  std::error_code ec;
  fs::recursive_directory_iterator it(dir, fs::directory_options::none, ec);
  if (ec) throw base::InputError(arg + ": cannot read directory: " + ec.message());
  for (const fs::recursive_directory_iterator end; it != end; it.increment(ec)) {
    if (ec) throw base::InputError(arg + ": cannot read directory: " + ec.message());
    const fs::path& p = it->path();
    if (p.extension() != ".yaml") continue;
    std::error_code type_ec;
    if (!fs::is_regular_file(it->status(type_ec))) continue;  // follows a link to a file
    relative.push_back(p.lexically_relative(dir));
  }
  if (ec) throw base::InputError(arg + ": cannot read directory: " + ec.message());
  SortPaths(relative);
  std::vector<fs::path> out;
  out.reserve(relative.size());
  for (const fs::path& r : relative) {
    fs::path file = fs::path(arg) / r;
    // Another regrasp document (an experiment, a study) sharing the directory is not a scene.
    const std::string format = DeclaredRegraspFormat(file);
    if (!format.empty() && !format.starts_with(kSceneFormatFamily)) {
      if (not_scenes) not_scenes->push_back(std::move(file));
      continue;
    }
    out.push_back(std::move(file));
  }
  return out;
}

// ------------------------------------------------------------------------------------------
// Numbers and text.

template <typename T>
std::optional<T> ParseInteger(std::string_view s) {
  T value{};
  if (s.empty()) return std::nullopt;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return value;
}

std::optional<double> ParseDouble(std::string_view s) {
  double value = 0.0;
  if (s.empty()) return std::nullopt;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec != std::errc() || end != s.data() + s.size() || !std::isfinite(value)) return std::nullopt;
  return value;
}

// The fields of one CSV record starting at `pos`; advances `pos` past its line end and `line`
// by the physical lines it spans.
std::vector<std::string> ReadCsvRecord(std::string_view text, std::size_t& pos, int& line,
                                       std::string_view source) {
  std::vector<std::string> fields;
  std::string field;
  const int first_line = line;
  bool quoted = false;
  bool after_quote = false;  // a closing quote was read: only , or a line end may follow
  while (true) {
    if (pos == text.size()) {
      if (quoted) {
        throw base::InputError(std::string(source) + ":" + std::to_string(first_line) +
                               ": unterminated quoted field");
      }
      fields.push_back(std::move(field));
      ++line;
      return fields;
    }
    const char c = text[pos++];
    if (quoted) {
      if (c == '"') {
        if (pos < text.size() && text[pos] == '"') {
          field += '"';
          ++pos;
        } else {
          quoted = false;
          after_quote = true;
        }
      } else {
        if (c == '\n') ++line;
        field += c;
      }
      continue;
    }
    if (c == ',') {
      fields.push_back(std::move(field));
      field.clear();
      after_quote = false;
    } else if (c == '\n' || (c == '\r' && pos < text.size() && text[pos] == '\n')) {
      if (c == '\r') ++pos;
      fields.push_back(std::move(field));
      ++line;
      return fields;
    } else if (after_quote) {
      throw base::InputError(std::string(source) + ":" + std::to_string(line) +
                             ": text after a closing quote");
    } else if (c == '"' && field.empty()) {
      quoted = true;
    } else if (c == '"') {
      throw base::InputError(std::string(source) + ":" + std::to_string(line) +
                             ": a double quote inside an unquoted field");
    } else {
      field += c;
    }
  }
}

std::vector<std::string_view> HeaderColumns() {
  std::vector<std::string_view> columns;
  std::string_view rest = kSummaryHeader;
  while (true) {
    const std::size_t comma = rest.find(',');
    columns.push_back(rest.substr(0, comma));
    if (comma == std::string_view::npos) break;
    rest.remove_prefix(comma + 1);
  }
  return columns;
}

// A reserved name would collide with the batch's own files in DIR.
std::string ReservedNameProblem(const std::string& name) {
  const auto ends_with = [&](std::string_view suffix) {
    return name.size() >= suffix.size() &&
           name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  if (name.starts_with('.') || ends_with(".partial") ||
      (name.starts_with("summary") && ends_with(".csv"))) {
    return "scene name '" + name +
           "' is reserved for the batch's own files (a name starting with '.', ending in "
           "'.partial' or like summary*.csv); rename the scene";
  }
  return "";
}

// The row's columns, in the order of summary.csv and batch-row.json.
internal::Columns RowColumns(const BatchRow& r) {
  internal::Columns columns = {{"index", r.index},
                               {"scene", r.scene},
                               {"file", r.file},
                               {"scene_sha256", r.scene_sha256},
                               {"status", std::string(ToString(r.status))}};
  internal::AddOutcomeColumns(columns, r);
  columns.push_back({"method", r.method});
  columns.push_back({"engine_version", r.engine_version});
  return columns;
}

}  // namespace

// ------------------------------------------------------------------------------------------

std::vector<fs::path> FindSceneFiles(const std::vector<std::string>& args,
                                     std::vector<fs::path>* not_scenes) {
  std::vector<fs::path> out;
  std::set<fs::path> seen;  // canonical paths
  for (const std::string& arg : args) {
    std::error_code ec;
    const fs::file_status status = fs::status(arg, ec);
    if (ec || !fs::exists(status)) {
      if (ec && ec != std::errc::no_such_file_or_directory) {
        throw base::InputError(arg + ": " + ec.message());
      }
      throw base::InputError(arg + ": no such file or directory");
    }
    std::vector<fs::path> found;
    if (fs::is_directory(status)) {
      found = YamlFilesBelow(arg, arg, not_scenes);
    } else {
      found.push_back(arg);
    }
    for (fs::path& f : found) {
      std::error_code canon_ec;
      fs::path canonical = fs::weakly_canonical(f, canon_ec);
      if (canon_ec) canonical = fs::absolute(f).lexically_normal();
      if (seen.insert(canonical).second) out.push_back(std::move(f));
    }
  }
  return out;
}

std::vector<BatchScene> LoadBatchScenes(const std::vector<fs::path>& files) {
  std::vector<BatchScene> scenes;
  std::map<std::string, fs::path> first_file_of_name;
  for (std::size_t i = 0; i < files.size(); ++i) {
    BatchScene s;
    s.index = static_cast<int>(i);
    s.file = files[i];
    s.name = files[i].stem().string();
    try {
      s.sha256 = base::FileSha256Hex(files[i]);
      const planner::Scene scene = formats::LoadSceneFile(files[i]);
      s.name = scene.name;
      s.method = scene.planner.method;
    } catch (const base::InputError& e) {
      s.problem = base::OneLine(e.what());
    }
    if (s.problem.empty()) s.problem = ReservedNameProblem(s.name);
    if (s.problem.empty()) {
      const auto [it, fresh] = first_file_of_name.emplace(s.name, s.file);
      if (!fresh) s.problem = "scene name " + s.name + " is also used by " + it->second.string();
    }
    scenes.push_back(std::move(s));
  }
  return scenes;
}

Shard ParseShard(std::string_view text) {
  const std::string shown = "--shard " + base::OneLine(std::string(text));
  const std::size_t slash = text.find('/');
  if (slash == std::string_view::npos) {
    throw base::InputError(shown +
                           ": expected I/N, e.g. --shard 0/4 (slice I of N, I from 0 to N-1)");
  }
  const auto i = ParseInteger<int>(text.substr(0, slash));
  const auto n = ParseInteger<int>(text.substr(slash + 1));
  if (!i || !n) {
    throw base::InputError(shown + ": I and N must be whole numbers, e.g. --shard 0/4");
  }
  if (*n < 1 || *n > kMaxShards) {
    throw base::InputError(shown + ": N must be 1.." + std::to_string(kMaxShards));
  }
  if (*i < 0 || *i >= *n) {
    throw base::InputError(shown + ": I must be in 0..N-1 (I is 0-based: --shard 0/" +
                           std::to_string(*n) + " .. --shard " + std::to_string(*n - 1) + "/" +
                           std::to_string(*n) + ")");
  }
  return {*i, *n};
}

bool InShard(int scene_index, Shard shard) {
  REGRASP_DEMAND(shard.count >= 1 && shard.index >= 0 && shard.index < shard.count);
  REGRASP_DEMAND(scene_index >= 0);
  return scene_index % shard.count == shard.index;
}

std::string SummaryFileName(Shard shard) {
  if (shard.count == 1) return "summary.csv";
  return "summary-" + std::to_string(shard.index) + "-of-" + std::to_string(shard.count) + ".csv";
}

std::optional<Shard> ShardOfSummaryFile(std::string_view file_name) {
  if (file_name == "summary.csv") return Shard{0, 1};
  constexpr std::string_view kPrefix = "summary-", kMiddle = "-of-", kSuffix = ".csv";
  if (!file_name.starts_with(kPrefix) || !file_name.ends_with(kSuffix)) return std::nullopt;
  std::string_view body =
      file_name.substr(kPrefix.size(), file_name.size() - kPrefix.size() - kSuffix.size());
  const std::size_t middle = body.find(kMiddle);
  if (middle == std::string_view::npos) return std::nullopt;
  const auto i = ParseInteger<int>(body.substr(0, middle));
  const auto n = ParseInteger<int>(body.substr(middle + kMiddle.size()));
  if (!i || !n || *n < 2 || *n > kMaxShards || *i < 0 || *i >= *n) return std::nullopt;
  // Only the spelling SummaryFileName writes (no leading zeros or signs).
  if (SummaryFileName({*i, *n}) != file_name) return std::nullopt;
  return Shard{*i, *n};
}

std::string_view ToString(BatchStatus status) {
  switch (status) {
    case BatchStatus::kFound:
      return "found";
    case BatchStatus::kExhausted:
      return "exhausted";
    case BatchStatus::kBudget:
      return "budget";
    case BatchStatus::kInvalid:
      return "invalid";
    case BatchStatus::kCrashed:
      return "crashed";
    case BatchStatus::kTimeout:
      return "timeout";
  }
  REGRASP_DEMAND_MSG(false, "unknown BatchStatus");
  return "";
}

std::optional<BatchStatus> ParseBatchStatus(std::string_view text) {
  for (int k = 0; k < kBatchStatusCount; ++k) {
    const auto status = static_cast<BatchStatus>(k);
    if (ToString(status) == text) return status;
  }
  return std::nullopt;
}

std::string SummaryCsv(const std::vector<BatchRow>& rows) {
  std::string out(kSummaryHeader);
  out += "\n";
  for (const BatchRow& r : rows) out += internal::CsvLineOf(RowColumns(r));
  return out;
}

void WriteSummaryFile(const fs::path& file, const std::vector<BatchRow>& rows) {
  base::WriteFileAtomically(file, SummaryCsv(rows));
}

std::vector<BatchRow> ParseSummaryCsv(std::string_view text, std::string_view source_name) {
  const std::string source(source_name);
  const std::vector<std::string_view> columns = HeaderColumns();
  std::size_t pos = 0;
  int line = 1;
  if (text.empty())
    throw base::InputError(source + ": empty file (expected the summary.csv header)");
  const std::vector<std::string> header = ReadCsvRecord(text, pos, line, source);
  if (header.size() != columns.size() ||
      !std::equal(header.begin(), header.end(), columns.begin())) {
    throw base::InputError(source + ":1: not a regrasp batch summary: the header must be " +
                           std::string(kSummaryHeader));
  }
  std::vector<BatchRow> rows;
  while (pos < text.size()) {
    const int row_line = line;
    const std::vector<std::string> f = ReadCsvRecord(text, pos, line, source);
    if (f.size() == 1 && f[0].empty() && pos == text.size())
      break;  // no newline after the last line
    const std::string where = source + ":" + std::to_string(row_line) + ": ";
    if (f.size() != columns.size()) {
      throw base::InputError(where + "expected " + std::to_string(columns.size()) +
                             " fields, got " + std::to_string(f.size()));
    }
    auto bad = [&](std::size_t k, const std::string& what) -> base::InputError {
      return base::InputError(where + std::string(columns[k]) + ": " + what + ", got '" +
                              base::OneLine(f[k]) + "'");
    };
    auto int_field = [&](std::size_t k, bool required) -> std::optional<int> {
      if (f[k].empty() && !required) return std::nullopt;
      const auto v = ParseInteger<int>(f[k]);
      if (!v || *v < 0) throw bad(k, "expected a whole number >= 0");
      return v;
    };
    BatchRow r;
    r.index = *int_field(0, true);
    r.scene = f[1];
    r.file = f[2];
    r.scene_sha256 = f[3];
    const auto status = ParseBatchStatus(f[4]);
    if (!status) {
      throw bad(4, "expected found, exhausted, budget, invalid, crashed or timeout");
    }
    r.status = *status;
    r.message = f[5];
    r.cf_transitions = int_field(6, false);
    r.nodes_start_tree = int_field(7, false);
    r.nodes_goal_tree = int_field(8, false);
    if (!f[9].empty()) {
      const auto steps = ParseInteger<long long>(f[9]);
      if (!steps || *steps < 0) throw bad(9, "expected a whole number >= 0");
      r.steps = steps;
    }
    if (!f[10].empty()) {
      const auto t = ParseDouble(f[10]);
      if (!t || *t < 0) throw bad(10, "expected a number of seconds >= 0");
      r.wall_time_s = t;
    }
    r.method = f[11];
    if (!r.method.empty() && !formats::ParsePlannerMethod(r.method)) {
      throw bad(11, "expected thesis, contact or empty (not known)");
    }
    r.engine_version = f[12];
    if (r.scene.empty()) throw bad(1, "expected a scene name");
    rows.push_back(std::move(r));
  }
  return rows;
}

std::string BatchRowJson(const BatchRow& r) {
  return internal::JsonRecord(kRowFormat, RowColumns(r)).dump(2) + "\n";
}

BatchRow ParseBatchRowJson(std::string_view text, std::string_view source_name) {
  const internal::RecordReader reader(text, source_name, kRowFormat);
  BatchRow r;
  const auto index = reader.IntCount("index");
  if (!index) reader.Fail("index: expected a whole number >= 0");
  r.index = *index;
  r.scene = reader.Text("scene");
  r.file = reader.Text("file");
  r.scene_sha256 = reader.Text("scene_sha256");
  r.status = reader.Status("status");
  static_cast<BatchOutcome&>(r) = reader.Outcome();
  // Rows recorded before the method was have no "method": not known.
  if (reader.json().contains("method")) r.method = reader.Method("method");
  r.engine_version = reader.Text("engine_version");
  return r;
}

ResumeDecision DecideResume(const fs::path& scene_dir, std::string_view scene_name,
                            std::string_view sha256, planner::PlannerMethod method, bool force,
                            std::span<const planner::PlannerOverride> overrides) {
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(scene_dir, ec)))
    return {ResumeAction::kPlan, "", std::nullopt};
  const fs::path row_file = scene_dir / internal::kRowFileName;
  if (!fs::is_directory(fs::symlink_status(scene_dir, ec)) ||
      !fs::is_regular_file(fs::symlink_status(row_file, ec))) {
    return {ResumeAction::kForeign, "", std::nullopt};
  }
  if (force) return {ResumeAction::kReplan, "--force", std::nullopt};
  BatchRow recorded;
  try {
    recorded = ParseBatchRowJson(base::ReadFile(row_file), row_file.string());
  } catch (const base::InputError& e) {
    return {ResumeAction::kReplan, std::string("its recorded row is unreadable (") + e.what() + ")",
            std::nullopt};
  }
  if (recorded.scene != scene_name) {
    return {ResumeAction::kReplan, "its recorded row is for scene " + recorded.scene, std::nullopt};
  }
  if (recorded.status != BatchStatus::kFound && recorded.status != BatchStatus::kExhausted &&
      recorded.status != BatchStatus::kBudget) {
    return {ResumeAction::kReplan,
            "its recorded row has status " + std::string(ToString(recorded.status)), std::nullopt};
  }
  if (recorded.scene_sha256 != sha256) {
    return {ResumeAction::kReplan, "scene file changed since it was planned", std::nullopt};
  }
  if (recorded.method.empty()) {
    return {ResumeAction::kReplan,
            "its recorded row does not say which planner method planned it (an older batch)",
            std::nullopt};
  }
  const std::string_view wanted = planner::ToString(method);
  if (recorded.method != wanted) {
    return {
        ResumeAction::kOtherMethod,
        "planned with method " + recorded.method + ", this run plans with " + std::string(wanted),
        std::nullopt};
  }
  // The planner options it was planned with, as its plan.json records them.
  std::vector<planner::PlannerOverride> planned_with;
  try {
    const fs::path plan_file = scene_dir / "plan.json";
    if (fs::exists(fs::symlink_status(plan_file, ec))) {
      const std::string text = base::ReadFile(plan_file, {"plan", 1u << 30});
      // Parsed only when it may hold the key: most folders' plans were planned without options.
      if (text.find("\"overrides\"") != std::string::npos)
        planned_with = formats::ReadPlanOverrides(text, plan_file.string());
    }
  } catch (const base::InputError& e) {
    return {ResumeAction::kReplan, std::string("its plan.json is unreadable (") + e.what() + ")",
            std::nullopt};
  }
  if (!std::equal(planned_with.begin(), planned_with.end(), overrides.begin(), overrides.end())) {
    return {ResumeAction::kOtherMethod,
            "planned with planner options " + formats::OverridesText(planned_with) +
                ", this run plans with " +
                formats::OverridesText({overrides.begin(), overrides.end()}),
            std::nullopt};
  }
  return {ResumeAction::kSkip, "", std::move(recorded)};
}

}  // namespace regrasp::app
