// A small writer of SVG 1.1 documents (no dependency): polygons, lines, circles, text and arrows,
// grouped, with every attribute value and text escaped for XML. `regrasp show` draws its grasp
// pictures with it (grasp_svg.h).
//
// Coordinates are SVG user units: x to the right, y *down*, origin at the top-left corner of the
// picture. A drawing in the W frame (y up) maps its points with SvgView. Numbers are written in
// fixed notation with 3 decimals (a thousandth of a pixel), "-0.000" as "0.000", so the same
// drawing gives the same bytes.
//
// What can fail: nothing but misuse (closing more groups than were opened, a non-finite
// coordinate), which is an internal error (REGRASP_DEMAND).
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "regrasp/geometry/vec2.h"

namespace regrasp::formats {

/// One attribute of an SVG element: its name (written as given: a plain XML name) and its value
/// (escaped when written).
struct SvgAttribute {
  std::string name;
  std::string value;
};
using SvgAttributes = std::vector<SvgAttribute>;

/// `text` with the five XML special characters escaped (& < > " ') and every control character
/// but tab, LF and CR (which XML 1.0 cannot hold) replaced by '?'. Other bytes pass unchanged.
std::string XmlEscape(std::string_view text);

/// `v` in fixed notation with 3 decimals ("12.500", "-0.250"); a value that rounds to zero is
/// "0.000", never "-0.000". REGRASP_DEMAND: v is finite.
std::string SvgNumber(double v);

/// The map from a rectangle of a y-up frame (the W frame of a scene, its length unit) onto SVG
/// user units (pixels, y down):
///   svg_x = left + (x - x_min) * scale,   svg_y = top + (y_max - y) * scale.
struct SvgView {
  double x_min = 0.0;
  double y_max = 0.0;
  /// Pixels per length unit, > 0.
  double scale = 1.0;
  double left = 0.0;
  double top = 0.0;

  /// The view that fits the box [lo, hi] into `width` pixels less a `margin` on each side (the
  /// box's height follows at the same scale), its top edge at `top` + margin.
  /// REGRASP_DEMAND: lo.x < hi.x, lo.y <= hi.y, width > 2 margin.
  static SvgView Fit(const geometry::Vec2& lo, const geometry::Vec2& hi, double width,
                     double margin, double top);
  /// A point of the y-up frame in SVG user units.
  geometry::Vec2 ToSvg(const geometry::Vec2& p) const {
    return {left + (p.x - x_min) * scale, top + (y_max - p.y) * scale};
  }
  /// A length of the y-up frame in pixels.
  double Length(double length) const { return length * scale; }
};

/// Builds one SVG document element by element. Non-copyable in spirit: one writer, one document.
class SvgWriter {
 public:
  /// The root <svg> of `width` x `height` pixels (viewBox "0 0 width height"), with the SVG
  /// namespace and `attributes` added to it (data-* attributes, say).
  SvgWriter(double width, double height, const SvgAttributes& attributes = {});

  /// Opens an element that holds others (<g>, <title>, ...): `<tag attributes...>`.
  void Open(std::string_view tag, const SvgAttributes& attributes = {});
  /// Closes the element opened last. REGRASP_DEMAND: one is open.
  void Close();

  /// <polygon points="x,y x,y ..."> of `points` (SVG user units).
  void Polygon(std::span<const geometry::Vec2> points, const SvgAttributes& attributes = {});
  /// <line x1 y1 x2 y2>.
  void Line(const geometry::Vec2& a, const geometry::Vec2& b, const SvgAttributes& attributes = {});
  /// <circle cx cy r>.
  void Circle(const geometry::Vec2& centre, double radius, const SvgAttributes& attributes = {});
  /// <rect x y width height>.
  void Rect(const geometry::Vec2& corner, double width, double height,
            const SvgAttributes& attributes = {});
  /// <text x y>text</text>, the text escaped.
  void Text(const geometry::Vec2& at, std::string_view text, const SvgAttributes& attributes = {});
  /// An arrow from `tail` to `tip`: <g attributes> holding a <line> from tail to tip and a
  /// triangular head <polygon> whose first point is the tip, `head_length` long and
  /// `head_width` wide (shortened to the arrow's length when longer); the group's attributes
  /// carry the style (stroke and fill). A zero-length arrow has the line only.
  void Arrow(const geometry::Vec2& tail, const geometry::Vec2& tip, double head_length,
             double head_width, const SvgAttributes& attributes = {});

  /// The whole document: the XML declaration, the root and everything added, every element
  /// still open closed, ending in a newline.
  std::string Finish();

 private:
  void Element(std::string_view tag, const SvgAttributes& attributes, std::string_view body,
               bool empty);

  std::string out_;
  std::vector<std::string> open_;
};

}  // namespace regrasp::formats
