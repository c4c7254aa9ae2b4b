// Pieces shared by batch.cc, batch_runner.cc and atlas.cc. Private to the app library.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>

#include "regrasp/base/number_text.h"  // ShortestDouble

namespace regrasp::app::internal {

/// The row a batch records in each planned scene's folder (DIR/<name>/batch-row.json).
inline constexpr std::string_view kRowFileName = "batch-row.json";

/// An optional count or time as JSON: the value, or null.
template <typename T>
nlohmann::ordered_json OptionalJson(const std::optional<T>& v) {
  return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
}

/// An optional count or time as a CSV field: the number (a double in its shortest text), or empty.
template <typename T>
std::string OptionalText(const std::optional<T>& v) {
  if (!v) return "";
  if constexpr (std::is_floating_point_v<T>) {
    return base::ShortestDouble(*v);
  } else {
    return std::to_string(*v);
  }
}

/// The outcome fields a batch row (BatchRow) and an atlas cell (AtlasCell) share, added to `j` in
/// the order of their JSON forms: message, cf_transitions, nodes_start_tree, nodes_goal_tree,
/// steps, wall_time_s.
template <typename Outcome>
void AddOutcomeJson(nlohmann::ordered_json& j, const Outcome& o) {
  j["message"] = o.message;
  j["cf_transitions"] = OptionalJson(o.cf_transitions);
  j["nodes_start_tree"] = OptionalJson(o.nodes_start_tree);
  j["nodes_goal_tree"] = OptionalJson(o.nodes_goal_tree);
  j["steps"] = OptionalJson(o.steps);
  j["wall_time_s"] = OptionalJson(o.wall_time_s);
}

/// `field` appended to a CSV line as RFC 4180 says: in double quotes (its quotes doubled) when
/// it holds a comma, a double quote, CR or LF; as it is otherwise.
void AppendCsvField(std::string& line, std::string_view field);

}  // namespace regrasp::app::internal
