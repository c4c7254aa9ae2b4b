// Tests for regrasp/formats/csv.h: RFC 4180 quoting, checked against hand-written fields and
// read back by an independent splitter that follows RFC 4180's grammar.
#include "regrasp/formats/csv.h"

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

namespace regrasp::formats {
namespace {

// RFC 4180 section 2, read literally: fields separated by commas, a field in double quotes
// may hold commas, CR, LF and doubled double quotes. One line (ending in "\n") only.
std::vector<std::string> SplitLine(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t k = 0; k + 1 < line.size(); ++k) {  // the last character is the "\n"
    const char c = line[k];
    if (quoted && c == '"' && line[k + 1] == '"') {
      fields.back() += '"';
      ++k;
    } else if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

// A field without a comma, quote, CR or LF is written as it is, numbers included; each of those
// four makes the field quoted, with quotes inside doubled. By hand.
TEST(CsvTest, FieldsByHand) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"", ""},
      {"heptagon-1-to-2", "heptagon-1-to-2"},
      {"0.125", "0.125"},
      {"it's a 'name' with spaces; and: colons", "it's a 'name' with spaces; and: colons"},
      {"a,b", "\"a,b\""},
      {"say \"hi\"", "\"say \"\"hi\"\"\""},
      {"\"", "\"\"\"\""},
      {"two\nlines", "\"two\nlines\""},
      {"cr\rhere", "\"cr\rhere\""},
  };
  for (const auto& [field, written] : cases) EXPECT_EQ(CsvField(field), written) << field;
}

// A line joins its fields with commas and ends in a newline.
TEST(CsvTest, LineJoinsFields) {
  EXPECT_EQ(CsvLine({}), "\n");
  EXPECT_EQ(CsvLine({""}), "\n");
  EXPECT_EQ(CsvLine({"", ""}), ",\n");
  EXPECT_EQ(CsvLine({"1", "found", "", "0.5"}), "1,found,,0.5\n");
  EXPECT_EQ(CsvLine({"a,b", "c"}), "\"a,b\",c\n");
}

// Whatever the fields hold, an RFC 4180 reader gets them back.
TEST(CsvTest, LinesReadBack) {
  const std::vector<std::vector<std::string>> cases = {
      {"plain", "1", "2.5"},
      {"", "", ""},
      {",", "\"", "\"\"", ",\",", "x"},
      {"multi\nline", "carriage\r\nreturn", "end"},
  };
  for (const auto& fields : cases) EXPECT_EQ(SplitLine(CsvLine(fields)), fields);
}

}  // namespace
}  // namespace regrasp::formats
