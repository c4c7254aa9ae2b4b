// The columns of a batch row or an atlas cell, written once for their CSV line and their JSON
// object, and the reader of such JSON records (batch_internal.h).
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "batch_internal.h"
#include "regrasp/base/check.h"
#include "regrasp/base/number_text.h"
#include "regrasp/base/text.h"
#include "regrasp/formats/csv.h"
#include "regrasp/formats/scene_file.h"

namespace regrasp::app {

using nlohmann::ordered_json;

namespace internal {

void AddOutcomeColumns(Columns& columns, const BatchOutcome& o) {
  columns.push_back({"message", o.message});
  columns.push_back({"cf_transitions", OptionalJson(o.cf_transitions)});
  columns.push_back({"nodes_start_tree", OptionalJson(o.nodes_start_tree)});
  columns.push_back({"nodes_goal_tree", OptionalJson(o.nodes_goal_tree)});
  columns.push_back({"steps", OptionalJson(o.steps)});
  columns.push_back({"wall_time_s", OptionalJson(o.wall_time_s)});
}

ordered_json JsonObject(const Columns& columns) {
  ordered_json j = ordered_json::object();
  for (const Column& c : columns) j[std::string(c.name)] = c.value;
  return j;
}

ordered_json JsonRecord(std::string_view format, const Columns& columns) {
  ordered_json j;
  j["format"] = format;
  for (const Column& c : columns) j[std::string(c.name)] = c.value;
  return j;
}

std::string CsvLineOf(const Columns& columns) {
  std::vector<std::string> fields;
  fields.reserve(columns.size());
  for (const Column& c : columns) {
    const ordered_json& v = c.value;
    if (v.is_string()) {
      fields.push_back(v.get<std::string>());
    } else if (v.is_number_unsigned()) {
      fields.push_back(std::to_string(v.get<unsigned long long>()));
    } else if (v.is_number_integer()) {
      fields.push_back(std::to_string(v.get<long long>()));
    } else if (v.is_number_float()) {
      fields.push_back(base::ShortestDouble(v.get<double>()));
    } else {
      REGRASP_DEMAND_MSG(v.is_null(), "column " + std::string(c.name) + " is not a CSV value");
      fields.emplace_back();
    }
  }
  return formats::CsvLine(fields);
}

RecordReader::RecordReader(std::string_view text, std::string_view source, std::string_view format)
    : source_(source), j_(nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false)) {
  if (j_.is_discarded() || !j_.is_object()) throw base::InputError(source_ + ": not a JSON object");
  if (!j_.contains("format") || j_["format"] != format) {
    throw base::InputError(source_ + ": format: expected " + std::string(format));
  }
}

void RecordReader::Fail(const std::string& key_and_problem) const {
  throw base::InputError(source_ + ": " + key_and_problem);
}

const nlohmann::json& RecordReader::Field(const char* key) const {
  if (!j_.contains(key)) Fail(std::string(key) + ": missing");
  return j_[key];
}

std::string RecordReader::Text(const char* key) const {
  const nlohmann::json& v = Field(key);
  if (!v.is_string()) Fail(std::string(key) + ": expected a string");
  return v.get<std::string>();
}

std::optional<long long> RecordReader::Count(const char* key) const {
  const nlohmann::json& v = Field(key);
  if (v.is_null()) return std::nullopt;
  if (!v.is_number_integer() || v.get<long long>() < 0)
    Fail(std::string(key) + ": expected a whole number >= 0 or null");
  return v.get<long long>();
}

std::optional<int> RecordReader::IntCount(const char* key) const {
  const auto v = Count(key);
  if (v && *v > std::numeric_limits<int>::max()) Fail(std::string(key) + ": too large");
  return v ? std::optional<int>(static_cast<int>(*v)) : std::nullopt;
}

BatchOutcome RecordReader::Outcome() const {
  BatchOutcome o;
  o.message = Text("message");
  o.cf_transitions = IntCount("cf_transitions");
  o.nodes_start_tree = IntCount("nodes_start_tree");
  o.nodes_goal_tree = IntCount("nodes_goal_tree");
  o.steps = Count("steps");
  const nlohmann::json& t = Field("wall_time_s");
  if (!t.is_null()) {
    if (!t.is_number() || t.get<double>() < 0) Fail("wall_time_s: expected a number >= 0 or null");
    o.wall_time_s = t.get<double>();
  }
  return o;
}

BatchStatus RecordReader::Status(const char* key) const {
  const auto status = ParseBatchStatus(Text(key));
  if (!status) Fail(std::string(key) + ": not a batch status");
  return *status;
}

std::string RecordReader::Method(const char* key) const {
  std::string method = Text(key);
  if (!method.empty() && !formats::ParsePlannerMethod(method))
    Fail(std::string(key) + ": expected thesis, contact or empty");
  return method;
}

}  // namespace internal

}  // namespace regrasp::app
