// Tests for regrasp/formats/csv.h: RFC 4180 quoting, checked against hand-written fields and
// read back by an independent splitter that follows RFC 4180's grammar.
#include "regrasp/formats/csv.h"

#include <gtest/gtest.h>

#include <string>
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

// A field without a comma, quote, CR or LF is written as it is, numbers included.
TEST(CsvTest, PlainFieldsAreNotQuoted) {
  EXPECT_EQ(CsvField(""), "");
  EXPECT_EQ(CsvField("heptagon-1-to-2"), "heptagon-1-to-2");
  EXPECT_EQ(CsvField("0.125"), "0.125");
  EXPECT_EQ(CsvField("it's a 'name' with spaces; and: colons"),
            "it's a 'name' with spaces; and: colons");
}

// Each of the four special characters makes the field quoted; quotes inside are doubled.
TEST(CsvTest, SpecialCharactersQuoteTheField) {
  EXPECT_EQ(CsvField("a,b"), "\"a,b\"");
  EXPECT_EQ(CsvField("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(CsvField("\""), "\"\"\"\"");
  EXPECT_EQ(CsvField("two\nlines"), "\"two\nlines\"");
  EXPECT_EQ(CsvField("cr\rhere"), "\"cr\rhere\"");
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
