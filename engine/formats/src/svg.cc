// The SVG writer (svg.h).
#include "regrasp/formats/svg.h"

#include <cmath>
#include <cstdio>

#include "regrasp/base/check.h"

namespace regrasp::formats {

std::string XmlEscape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    switch (ch) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += (c < 0x20 && ch != '\t' && ch != '\n' && ch != '\r') || c == 0x7f ? '?' : ch;
    }
  }
  return out;
}

std::string SvgNumber(double v) {
  REGRASP_DEMAND(std::isfinite(v));
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  std::string s(buf);
  if (s == "-0.000") s = "0.000";
  return s;
}

SvgView SvgView::Fit(const geometry::Vec2& lo, const geometry::Vec2& hi, double width,
                     double margin, double top) {
  REGRASP_DEMAND(hi.x > lo.x && hi.y >= lo.y && width > 2.0 * margin);
  SvgView view;
  view.scale = (width - 2.0 * margin) / (hi.x - lo.x);
  view.x_min = lo.x;
  view.y_max = hi.y;
  view.left = margin;
  view.top = top + margin;
  return view;
}

SvgWriter::SvgWriter(double width, double height, const SvgAttributes& attributes) {
  out_ = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  SvgAttributes root{{"xmlns", "http://www.w3.org/2000/svg"},
                     {"width", SvgNumber(width)},
                     {"height", SvgNumber(height)},
                     {"viewBox", "0 0 " + SvgNumber(width) + " " + SvgNumber(height)}};
  root.insert(root.end(), attributes.begin(), attributes.end());
  Open("svg", root);
}

void SvgWriter::Element(std::string_view tag, const SvgAttributes& attributes,
                        std::string_view body, bool empty) {
  out_ += std::string(open_.size(), ' ');
  out_ += '<';
  out_ += tag;
  for (const SvgAttribute& a : attributes) {
    out_ += ' ';
    out_ += a.name;
    out_ += "=\"";
    out_ += XmlEscape(a.value);
    out_ += '"';
  }
  if (empty) {
    out_ += "/>\n";
  } else {
    out_ += '>';
    out_ += XmlEscape(body);
    out_ += "</";
    out_ += tag;
    out_ += ">\n";
  }
}

void SvgWriter::Open(std::string_view tag, const SvgAttributes& attributes) {
  out_ += std::string(open_.size(), ' ');
  out_ += '<';
  out_ += tag;
  for (const SvgAttribute& a : attributes) {
    out_ += ' ' + a.name + "=\"" + XmlEscape(a.value) + '"';
  }
  out_ += ">\n";
  open_.emplace_back(tag);
}

void SvgWriter::Close() {
  REGRASP_DEMAND(!open_.empty());
  const std::string tag = open_.back();
  open_.pop_back();
  out_ += std::string(open_.size(), ' ') + "</" + tag + ">\n";
}

void SvgWriter::Polygon(std::span<const geometry::Vec2> points, const SvgAttributes& attributes) {
  std::string list;
  for (const geometry::Vec2& p : points) {
    if (!list.empty()) list += ' ';
    list += SvgNumber(p.x) + "," + SvgNumber(p.y);
  }
  SvgAttributes all{{"points", list}};
  all.insert(all.end(), attributes.begin(), attributes.end());
  Element("polygon", all, "", true);
}

void SvgWriter::Line(const geometry::Vec2& a, const geometry::Vec2& b,
                     const SvgAttributes& attributes) {
  SvgAttributes all{{"x1", SvgNumber(a.x)},
                    {"y1", SvgNumber(a.y)},
                    {"x2", SvgNumber(b.x)},
                    {"y2", SvgNumber(b.y)}};
  all.insert(all.end(), attributes.begin(), attributes.end());
  Element("line", all, "", true);
}

void SvgWriter::Circle(const geometry::Vec2& centre, double radius,
                       const SvgAttributes& attributes) {
  SvgAttributes all{
      {"cx", SvgNumber(centre.x)}, {"cy", SvgNumber(centre.y)}, {"r", SvgNumber(radius)}};
  all.insert(all.end(), attributes.begin(), attributes.end());
  Element("circle", all, "", true);
}

void SvgWriter::Rect(const geometry::Vec2& corner, double width, double height,
                     const SvgAttributes& attributes) {
  SvgAttributes all{{"x", SvgNumber(corner.x)},
                    {"y", SvgNumber(corner.y)},
                    {"width", SvgNumber(width)},
                    {"height", SvgNumber(height)}};
  all.insert(all.end(), attributes.begin(), attributes.end());
  Element("rect", all, "", true);
}

void SvgWriter::Text(const geometry::Vec2& at, std::string_view text,
                     const SvgAttributes& attributes) {
  SvgAttributes all{{"x", SvgNumber(at.x)}, {"y", SvgNumber(at.y)}};
  all.insert(all.end(), attributes.begin(), attributes.end());
  Element("text", all, text, false);
}

void SvgWriter::Arrow(const geometry::Vec2& tail, const geometry::Vec2& tip, double head_length,
                      double head_width, const SvgAttributes& attributes) {
  Open("g", attributes);
  Line(tail, tip);
  const double length = geometry::Distance(tail, tip);
  if (length > 0.0) {
    const geometry::Vec2 along = (tip - tail) / length;
    const geometry::Vec2 across{-along.y, along.x};
    const double h = std::min(head_length, length);
    const double w = head_length > 0.0 ? head_width * h / head_length : 0.0;
    const geometry::Vec2 base = tip - along * h;
    const geometry::Vec2 head[] = {tip, base + across * (w / 2), base - across * (w / 2)};
    Polygon(head);
  }
  Close();
}

std::string SvgWriter::Finish() {
  while (!open_.empty()) Close();
  return out_;
}

}  // namespace regrasp::formats
