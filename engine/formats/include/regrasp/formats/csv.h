// CSV text as RFC 4180 writes it: the one field quoting of every regrasp CSV file (batch
// summaries, atlases, comparisons, the reaching experiment's study tables).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace regrasp::formats {

/// `field` as one CSV field: enclosed in double quotes, its double quotes doubled, when it
/// holds a comma, a double quote, CR or LF; as it is otherwise (so a number or a name without
/// those characters is never quoted).
std::string CsvField(std::string_view field);

/// The fields as one CSV line: each as CsvField gives it, separated by commas, ending in "\n".
/// No fields give "\n" (an empty line).
std::string CsvLine(const std::vector<std::string>& fields);

}  // namespace regrasp::formats
