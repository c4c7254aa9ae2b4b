// Tests for regrasp/formats/svg.h: escaping, number text, the y-up view, and documents read back
// by a small independent scan of their elements.
#include "regrasp/formats/svg.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "regrasp/base/check.h"

namespace regrasp::formats {
namespace {

using geometry::Vec2;

// Every start tag "<name" in `doc`, in order (declarations and end tags left out).
std::vector<std::string> Tags(const std::string& doc) {
  std::vector<std::string> tags;
  for (std::size_t k = doc.find('<'); k != std::string::npos; k = doc.find('<', k + 1)) {
    if (doc[k + 1] == '/' || doc[k + 1] == '?') continue;
    const std::size_t end = doc.find_first_of(" />", k + 1);
    tags.push_back(doc.substr(k + 1, end - k - 1));
  }
  return tags;
}

int Count(const std::string& doc, const std::string& what) {
  int n = 0;
  for (std::size_t k = doc.find(what); k != std::string::npos; k = doc.find(what, k + 1)) ++n;
  return n;
}

// The five XML specials are escaped, other text passes unchanged.
TEST(SvgWriterTest, XmlEscapeEscapesTheFiveSpecials) {
  EXPECT_EQ(XmlEscape(R"(a<b>&"c'd)"), "a&lt;b&gt;&amp;&quot;c&apos;d");
  EXPECT_EQ(XmlEscape("P0:ee(e1) | P1:ve(v4,e2)"), "P0:ee(e1) | P1:ve(v4,e2)");
  EXPECT_EQ(XmlEscape("\xc3\xbc"), "\xc3\xbc");  // UTF-8 bytes unchanged
}

// Control characters XML 1.0 cannot hold become '?'; tab, LF and CR stay.
TEST(SvgWriterTest, XmlEscapeReplacesControlCharacters) {
  EXPECT_EQ(XmlEscape(std::string("a\0b\x01\x1f\x7f", 6)), "a?b???");
  EXPECT_EQ(XmlEscape("a\tb\nc\rd"), "a\tb\nc\rd");
}

// Fixed notation, 3 decimals, no negative zero; a non-finite value is a bug.
TEST(SvgWriterTest, SvgNumberIsFixedWithThreeDecimals) {
  EXPECT_EQ(SvgNumber(12.5), "12.500");
  EXPECT_EQ(SvgNumber(-0.25), "-0.250");
  EXPECT_EQ(SvgNumber(1.0 / 3.0), "0.333");
  EXPECT_EQ(SvgNumber(-0.0), "0.000");
  EXPECT_EQ(SvgNumber(-0.0004), "0.000");
  EXPECT_EQ(SvgNumber(1e6), "1000000.000");
  EXPECT_THROW((void)SvgNumber(std::numeric_limits<double>::quiet_NaN()), base::InternalError);
  EXPECT_THROW((void)SvgNumber(std::numeric_limits<double>::infinity()), base::InternalError);
}

// The view maps the box's top-left corner to (margin, top + margin) and flips y, at the scale
// that fits its width.
TEST(SvgWriterTest, ViewFitsTheBoxAndFlipsY) {
  const SvgView view = SvgView::Fit({-50, -10}, {50, 40}, 220, 10, 30);
  EXPECT_DOUBLE_EQ(view.scale, 2.0);  // (220 - 2 * 10) / 100
  const Vec2 top_left = view.ToSvg({-50, 40});
  EXPECT_DOUBLE_EQ(top_left.x, 10.0);
  EXPECT_DOUBLE_EQ(top_left.y, 40.0);
  const Vec2 bottom_right = view.ToSvg({50, -10});
  EXPECT_DOUBLE_EQ(bottom_right.x, 210.0);
  EXPECT_DOUBLE_EQ(bottom_right.y, 140.0);  // 40 + 50 * 2: y grows downward
  EXPECT_DOUBLE_EQ(view.Length(3.0), 6.0);
  EXPECT_THROW((void)SvgView::Fit({0, 0}, {0, 1}, 100, 10, 0), base::InternalError);  // no width
  EXPECT_THROW((void)SvgView::Fit({0, 0}, {1, 1}, 20, 10, 0), base::InternalError);   // no room
}

// Tiny and huge boxes give finite, proportional maps.
TEST(SvgWriterTest, ViewOfTinyAndHugeBoxes) {
  for (const double size : {1e-9, 1e6}) {
    const SvgView view = SvgView::Fit({0, 0}, {size, size}, 110, 5, 0);
    EXPECT_NEAR(view.ToSvg({size, 0}).x, 105.0, 1e-9);
    EXPECT_NEAR(view.ToSvg({0, 0}).y, 105.0, 1e-9);
  }
}

// A document: the XML declaration, the root with its namespace and size, elements in order,
// every open group closed by Finish, attribute values and text escaped.
TEST(SvgWriterTest, WritesAWellFormedDocument) {
  SvgWriter svg(200, 100, {{"data-scene", "a&b"}});
  svg.Open("g", {{"id", "hand"}});
  const std::vector<Vec2> triangle{{0, 0}, {10, 0}, {0, 10}};
  svg.Polygon(triangle, {{"class", "palm"}});
  svg.Line({1, 2}, {3, 4});
  svg.Circle({5, 6}, 1.5, {{"class", "contact"}});
  svg.Open("g");
  svg.Text({7, 8}, "v<0>", {{"class", "vertex-label"}});
  const std::string doc = svg.Finish();
  EXPECT_EQ(doc.rfind("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg ", 0), 0u);
  EXPECT_NE(doc.find("xmlns=\"http://www.w3.org/2000/svg\""), std::string::npos);
  EXPECT_NE(doc.find("width=\"200.000\" height=\"100.000\" viewBox=\"0 0 200.000 100.000\""),
            std::string::npos);
  EXPECT_NE(doc.find("data-scene=\"a&amp;b\""), std::string::npos);
  EXPECT_EQ(Tags(doc),
            (std::vector<std::string>{"svg", "g", "polygon", "line", "circle", "g", "text"}));
  EXPECT_NE(doc.find("points=\"0.000,0.000 10.000,0.000 0.000,10.000\""), std::string::npos);
  EXPECT_NE(doc.find("x1=\"1.000\" y1=\"2.000\" x2=\"3.000\" y2=\"4.000\""), std::string::npos);
  EXPECT_NE(doc.find("cx=\"5.000\" cy=\"6.000\" r=\"1.500\""), std::string::npos);
  EXPECT_NE(doc.find(">v&lt;0&gt;</text>"), std::string::npos);
  EXPECT_EQ(Count(doc, "<g"), Count(doc, "</g>"));
  EXPECT_EQ(Count(doc, "</svg>"), 1);
  EXPECT_EQ(doc.back(), '\n');
}

// Close with nothing open (the root included) is a bug.
TEST(SvgWriterTest, ClosingMoreThanWasOpenedIsABug) {
  SvgWriter svg(10, 10);
  svg.Close();  // the root
  EXPECT_THROW(svg.Close(), base::InternalError);
}

// An arrow is a group of a line from tail to tip and a head whose first point is the tip, the
// head's base head_length back along the arrow and head_width wide.
TEST(SvgWriterTest, ArrowRunsFromTailToTip) {
  SvgWriter svg(100, 100);
  svg.Arrow({10, 50}, {60, 50}, 10, 6, {{"class", "force"}});
  const std::string doc = svg.Finish();
  EXPECT_EQ(Tags(doc), (std::vector<std::string>{"svg", "g", "line", "polygon"}));
  EXPECT_NE(doc.find("<g class=\"force\">"), std::string::npos);
  EXPECT_NE(doc.find("x1=\"10.000\" y1=\"50.000\" x2=\"60.000\" y2=\"50.000\""), std::string::npos);
  EXPECT_NE(doc.find("points=\"60.000,50.000 50.000,53.000 50.000,47.000\""), std::string::npos);
}

// A head longer than the arrow is shortened to it (width in proportion); a zero-length arrow
// has its line only.
TEST(SvgWriterTest, ShortAndZeroLengthArrows) {
  SvgWriter a(100, 100);
  a.Arrow({0, 0}, {0, 5}, 10, 6);
  EXPECT_NE(a.Finish().find("points=\"0.000,5.000 -1.500,0.000 1.500,0.000\""), std::string::npos);
  SvgWriter b(100, 100);
  b.Arrow({3, 3}, {3, 3}, 10, 6);
  EXPECT_EQ(Tags(b.Finish()), (std::vector<std::string>{"svg", "g", "line"}));
}

}  // namespace
}  // namespace regrasp::formats
