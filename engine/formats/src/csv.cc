// RFC 4180 fields and lines (csv.h).
#include "regrasp/formats/csv.h"

namespace regrasp::formats {

std::string CsvField(std::string_view field) {
  if (field.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(field);
  std::string out = "\"";
  for (char c : field) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string CsvLine(const std::vector<std::string>& fields) {
  std::string line;
  for (std::size_t k = 0; k < fields.size(); ++k) {
    if (k > 0) line += ',';
    line += CsvField(fields[k]);
  }
  return line + "\n";
}

}  // namespace regrasp::formats
