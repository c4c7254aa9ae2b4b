// Pieces shared by batch.cc, batch_runner.cc, batch_worker.cc, worker_process.cc and atlas.cc.
// Private to the app library.
//
// A batch row, an atlas cell and a worker's result record (batch_worker.h) are each written as
// JSON and, the first two, as a CSV line with the same columns in the same order. Each record
// lists its columns once (name and value); JsonRecord/JsonObject and CsvLineOf make the forms.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "regrasp/app/batch.h"

namespace regrasp::app::internal {

/// The row a batch records in each planned scene's folder (DIR/<name>/batch-row.json).
inline constexpr std::string_view kRowFileName = "batch-row.json";

/// One column of a record: its name, and its value as a string, a whole number, a number or
/// null (a value the record does not have).
struct Column {
  std::string_view name;
  nlohmann::ordered_json value;
};
using Columns = std::vector<Column>;

/// An optional count or time as a column value: the value, or null.
template <typename T>
nlohmann::ordered_json OptionalJson(const std::optional<T>& v) {
  return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
}

/// Appends the outcome's columns: message, cf_transitions, nodes_start_tree, nodes_goal_tree,
/// steps, wall_time_s.
void AddOutcomeColumns(Columns& columns, const BatchOutcome& outcome);

/// The columns as a JSON object, keys in column order.
nlohmann::ordered_json JsonObject(const Columns& columns);

/// {"format": format, then the columns}.
nlohmann::ordered_json JsonRecord(std::string_view format, const Columns& columns);

/// The column values as one CSV line (formats::CsvLine): a string as it is, a whole number in
/// decimal, a number in the shortest text that parses back to it, null as an empty field.
std::string CsvLineOf(const Columns& columns);

/// Reads the columns of a JSON record back, naming `source` and the key in every error
/// (InputError "<source>: <key>: <what is wrong>").
class RecordReader {
 public:
  /// Throws InputError "<source>: not a JSON object" or "<source>: format: expected <format>".
  RecordReader(std::string_view text, std::string_view source, std::string_view format);

  const nlohmann::json& json() const { return j_; }
  /// The value of `key`; throws when it is missing.
  const nlohmann::json& Field(const char* key) const;
  std::string Text(const char* key) const;
  /// A whole number >= 0, or nullopt for null.
  std::optional<long long> Count(const char* key) const;
  /// Count() that also fits an int.
  std::optional<int> IntCount(const char* key) const;
  /// The outcome's columns (AddOutcomeColumns): wall_time_s a number >= 0 or null.
  BatchOutcome Outcome() const;
  /// A batch status name (ToString(BatchStatus)).
  BatchStatus Status(const char* key) const;
  /// "", "thesis" or "contact".
  std::string Method(const char* key) const;
  [[noreturn]] void Fail(const std::string& key_and_problem) const;

 private:
  std::string source_;
  nlohmann::json j_;
};

}  // namespace regrasp::app::internal
