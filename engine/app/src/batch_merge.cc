// Merging shard summaries for `regrasp batch-merge` (batch.h, MergeSummaries): finding the
// summary files, checking they belong together, and the merged rows.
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
#include "regrasp/app/batch.h"
#include "regrasp/base/check.h"
#include "regrasp/base/files.h"
#include "regrasp/base/sha256.h"
#include "regrasp/formats/scene_file.h"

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

MergeResult MergeSummaries(const std::vector<SummaryInput>& inputs, bool allow_mixed_versions) {
  MergeResult result;
  std::map<int, std::pair<const BatchRow*, const SummaryInput*>> by_index;
  std::map<std::string, std::pair<const BatchRow*, const SummaryInput*>> planned_by_name;
  std::map<std::string, std::pair<int, std::string>> versions;  // version -> rows, first source
  std::map<std::string, std::pair<int, std::string>> methods;   // method -> rows, first source
  std::optional<std::pair<int, std::string>> shard_count;       // N, the first file that said it
  std::set<int> shards_given;
  for (const SummaryInput& input : inputs) {
    if (input.shard && input.shard->count > 1) {
      if (shard_count && shard_count->first != input.shard->count) {
        throw base::InputError(input.source + ": a slice of " + std::to_string(input.shard->count) +
                               " shards, but " + shard_count->second + " is a slice of " +
                               std::to_string(shard_count->first) +
                               ": merge the shards of one run");
      }
      if (!shard_count) shard_count = {input.shard->count, input.source};
      shards_given.insert(input.shard->index);
    }
    for (const BatchRow& r : input.rows) {
      if (input.shard && !InShard(r.index, *input.shard)) {
        throw base::InputError(input.source + ": index " + std::to_string(r.index) + " (scene " +
                               r.scene + ") does not belong to shard " +
                               std::to_string(input.shard->index) + "/" +
                               std::to_string(input.shard->count) + " (index mod N must be I)");
      }
      const auto [it, fresh] = by_index.emplace(r.index, std::pair(&r, &input));
      if (!fresh) {
        throw base::InputError("index " + std::to_string(r.index) + " appears twice: scene " +
                               r.scene + " in " + input.source + " and scene " +
                               it->second.first->scene + " in " + it->second.second->source +
                               " (overlapping summaries)");
      }
      if (r.status != BatchStatus::kInvalid) {
        const auto [named, fresh_name] = planned_by_name.emplace(r.scene, std::pair(&r, &input));
        if (!fresh_name) {
          throw base::InputError(
              "scene " + r.scene + " appears twice: index " + std::to_string(r.index) + " in " +
              input.source + " and index " + std::to_string(named->second.first->index) + " in " +
              named->second.second->source + " (summaries of different scene lists?)");
        }
      }
      if (!r.engine_version.empty()) {
        auto& [count, first] = versions[r.engine_version];
        if (count++ == 0) first = input.source;
      }
      if (!r.method.empty()) {
        auto& [count, first] = methods[r.method];
        if (count++ == 0) first = input.source;
      }
    }
  }
  if (versions.size() > 1 && !allow_mixed_versions) {
    std::string list;
    for (const auto& [version, seen] : versions) {
      if (!list.empty()) list += ", ";
      list += version + " (" + std::to_string(seen.first) + " rows, first in " + seen.second + ")";
    }
    throw base::InputError("the rows come from different engine versions: " + list +
                           "; re-plan with one engine or pass --allow-mixed-versions");
  }
  for (const auto& [index, entry] : by_index) result.rows.push_back(*entry.first);
  if (methods.size() > 1) {
    std::string list;
    for (const auto& [method, seen] : methods) {
      if (!list.empty()) list += ", ";
      list += method + " (" + std::to_string(seen.first) + " rows, first in " + seen.second + ")";
    }
    result.warnings.push_back("the rows were planned with different methods: " + list +
                              " (see the method column)");
  }

  if (!by_index.empty()) {
    std::vector<int> missing;
    const int last = by_index.rbegin()->first;
    for (int k = 0; k <= last; ++k) {
      if (!by_index.count(k)) missing.push_back(k);
    }
    if (!missing.empty()) {
      std::string list;
      for (std::size_t k = 0; k < missing.size() && k < 20; ++k) {
        list += (k ? ", " : "") + std::to_string(missing[k]);
      }
      if (missing.size() > 20) list += ", ...";
      result.warnings.push_back(std::to_string(missing.size()) + " of indices 0.." +
                                std::to_string(last) + " missing (" + list +
                                "): a shard not yet run, interrupted or not given?");
    }
  }
  if (shard_count) {
    std::string list;
    for (int i = 0; i < shard_count->first; ++i) {
      if (!shards_given.count(i)) list += (list.empty() ? "" : ", ") + std::to_string(i);
    }
    if (!list.empty()) {
      result.warnings.push_back("no summary for shard(s) " + list + " of " +
                                std::to_string(shard_count->first));
    }
  }
  return result;
}

}  // namespace regrasp::app
