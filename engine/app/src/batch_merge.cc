// Merging shard summaries for `regrasp batch-merge` (batch.h, MergeSummaries): finding the
// summary files, checking they belong together, and the merged rows.
#include <algorithm>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "regrasp/app/batch.h"
#include "regrasp/base/check.h"
#include "regrasp/base/files.h"

namespace regrasp::app {

namespace fs = std::filesystem;

std::vector<SummaryInput> ReadSummaryInputs(const std::vector<std::string>& args) {
  std::vector<SummaryInput> inputs;
  for (const std::string& arg : args) {
    std::error_code ec;
    const fs::file_status status = fs::status(arg, ec);
    if (ec || !fs::exists(status)) throw base::InputError(arg + ": no such file or directory");
    std::vector<fs::path> files;
    if (fs::is_directory(status)) {
      std::vector<std::pair<Shard, fs::path>> shards;
      bool has_plain = false;
      for (const fs::directory_entry& e : fs::directory_iterator(arg, ec)) {
        const auto shard = ShardOfSummaryFile(e.path().filename().string());
        if (!shard || !e.is_regular_file()) continue;
        if (shard->count == 1) {
          has_plain = true;
        } else {
          shards.emplace_back(*shard, e.path());
        }
      }
      if (ec) throw base::InputError(arg + ": cannot read directory: " + ec.message());
      if (has_plain && !shards.empty()) {
        throw base::InputError(arg +
                               ": holds both summary.csv and shard summaries (summary-I-of-N.csv); "
                               "name the files to merge");
      }
      if (!has_plain && shards.empty()) {
        throw base::InputError(arg +
                               ": no summary.csv or summary-I-of-N.csv (has the batch run there?)");
      }
      std::sort(shards.begin(), shards.end(), [](const auto& a, const auto& b) {
        return std::pair(a.first.count, a.first.index) < std::pair(b.first.count, b.first.index);
      });
      if (has_plain) files.push_back(fs::path(arg) / "summary.csv");
      for (const auto& [shard, path] : shards) files.push_back(path);
    } else {
      files.push_back(arg);
    }
    for (const fs::path& file : files) {
      SummaryInput input;
      input.source = file.string();
      input.shard = ShardOfSummaryFile(file.filename().string());
      input.rows = ParseSummaryCsv(base::ReadFile(file), input.source);
      inputs.push_back(std::move(input));
    }
  }
  return inputs;
}

namespace {

// Where a row was read: the row and its summary.
using RowAt = std::pair<const BatchRow*, const SummaryInput*>;
// A column's values: value -> (rows with it, the first summary holding it).
using Tally = std::map<std::string, std::pair<int, std::string>>;

void Count(Tally& tally, const std::string& value, const std::string& source) {
  if (value.empty()) return;
  auto& [count, first] = tally[value];
  if (count++ == 0) first = source;
}

// "a (3 rows, first in X), b (1 rows, first in Y)".
std::string TallyList(const Tally& tally) {
  std::string list;
  for (const auto& [value, seen] : tally) {
    if (!list.empty()) list += ", ";
    list += value + " (" + std::to_string(seen.first) + " rows, first in " + seen.second + ")";
  }
  return list;
}

// The rows and shards seen so far; refuses what cannot be merged as it comes.
struct Merger {
  std::map<int, RowAt> by_index;
  std::map<std::string, RowAt> planned_by_name;
  Tally versions;
  Tally methods;
  std::optional<std::pair<int, std::string>> shard_count;  // N, the first file that said it
  std::set<int> shards_given;

  void AddShard(const SummaryInput& input) {
    if (!input.shard || input.shard->count == 1) return;
    if (shard_count && shard_count->first != input.shard->count) {
      throw base::InputError(input.source + ": a slice of " + std::to_string(input.shard->count) +
                             " shards, but " + shard_count->second + " is a slice of " +
                             std::to_string(shard_count->first) + ": merge the shards of one run");
    }
    if (!shard_count) shard_count = {input.shard->count, input.source};
    shards_given.insert(input.shard->index);
  }

  void AddRow(const BatchRow& r, const SummaryInput& input) {
    if (input.shard && !InShard(r.index, *input.shard)) {
      throw base::InputError(input.source + ": index " + std::to_string(r.index) + " (scene " +
                             r.scene + ") does not belong to shard " +
                             std::to_string(input.shard->index) + "/" +
                             std::to_string(input.shard->count) + " (index mod N must be I)");
    }
    const auto [it, fresh] = by_index.emplace(r.index, RowAt(&r, &input));
    if (!fresh) {
      throw base::InputError("index " + std::to_string(r.index) + " appears twice: scene " +
                             r.scene + " in " + input.source + " and scene " +
                             it->second.first->scene + " in " + it->second.second->source +
                             " (overlapping summaries)");
    }
    if (r.status != BatchStatus::kInvalid) {
      const auto [named, fresh_name] = planned_by_name.emplace(r.scene, RowAt(&r, &input));
      if (!fresh_name) {
        throw base::InputError(
            "scene " + r.scene + " appears twice: index " + std::to_string(r.index) + " in " +
            input.source + " and index " + std::to_string(named->second.first->index) + " in " +
            named->second.second->source + " (summaries of different scene lists?)");
      }
    }
    Count(versions, r.engine_version, input.source);
    Count(methods, r.method, input.source);
  }

  // The indices below the largest one that no summary holds; nullopt when none is missing.
  std::optional<std::string> MissingIndicesWarning() const {
    if (by_index.empty()) return std::nullopt;
    std::vector<int> missing;
    const int last = by_index.rbegin()->first;
    for (int k = 0; k <= last; ++k) {
      if (!by_index.count(k)) missing.push_back(k);
    }
    if (missing.empty()) return std::nullopt;
    std::string list;
    for (std::size_t k = 0; k < missing.size() && k < 20; ++k) {
      list += (k ? ", " : "") + std::to_string(missing[k]);
    }
    if (missing.size() > 20) list += ", ...";
    return std::to_string(missing.size()) + " of indices 0.." + std::to_string(last) +
           " missing (" + list + "): a shard not yet run, interrupted or not given?";
  }

  // The shards of the run's N that were not given; nullopt when none is missing.
  std::optional<std::string> MissingShardsWarning() const {
    if (!shard_count) return std::nullopt;
    std::string list;
    for (int i = 0; i < shard_count->first; ++i) {
      if (!shards_given.count(i)) list += (list.empty() ? "" : ", ") + std::to_string(i);
    }
    if (list.empty()) return std::nullopt;
    return "no summary for shard(s) " + list + " of " + std::to_string(shard_count->first);
  }
};

}  // namespace

MergeResult MergeSummaries(const std::vector<SummaryInput>& inputs, bool allow_mixed_versions) {
  Merger merger;
  for (const SummaryInput& input : inputs) {
    merger.AddShard(input);
    for (const BatchRow& r : input.rows) merger.AddRow(r, input);
  }
  if (merger.versions.size() > 1 && !allow_mixed_versions) {
    throw base::InputError(
        "the rows come from different engine versions: " + TallyList(merger.versions) +
        "; re-plan with one engine or pass --allow-mixed-versions");
  }
  MergeResult result;
  for (const auto& [index, entry] : merger.by_index) result.rows.push_back(*entry.first);
  if (merger.methods.size() > 1) {
    result.warnings.push_back("the rows were planned with different methods: " +
                              TallyList(merger.methods) + " (see the method column)");
  }
  for (const auto& warning : {merger.MissingIndicesWarning(), merger.MissingShardsWarning()}) {
    if (warning) result.warnings.push_back(*warning);
  }
  return result;
}

}  // namespace regrasp::app
