// The picture of one grasp as `regrasp show` draws it (docs/formats.md §2, "regrasp show"): an SVG
// document (svg.h) of the hand, the object with its vertex and edge numbers, the contacts, the
// contact forces as arrows and the grasp's contact formation and condition as `regrasp inspect`
// reports them.
//
// The document, so that a script can check it against `regrasp inspect --json`:
//   <svg data-scene="NAME" data-grasp="start|goal" data-scale="S" data-x-min="X" data-y-max="Y"
//        data-left="L" data-top="T" data-force-scale="F">
//     W (scene length unit, y up) maps to SVG user units (pixels, y down) as SvgView says:
//       svg_x = L + (x - X) * S,   svg_y = T + (Y - y) * S.
//   <text class="title">, <text class="cf">cf: CF</text>, <text class="grasp">grasp: CONDITION
//     </text>, <text class="joints">, <text class="pose">: the inspect text's lines (§2).
//   <g id="hand">: <polygon class="palm|link" data-hand-polygon="k"> per hand polygon, in W.
//   <g id="object">: <polygon class="object"> (its vertices in order: vertex i first),
//     <circle class="cog"> at the centre of gravity.
//   <g id="vertex-labels">: <text class="vertex-label" data-vertex="i">vi</text> per object
//     vertex, anchored (text-anchor middle, dominant-baseline central) at
//     c + kVertexLabelInset (v_i - c), c the centre of gravity: just inside the vertex.
//   <g id="edge-labels">: <text class="edge-label" data-edge="i">ei</text> per object edge (from
//     vertex i to i + 1), anchored at its midpoint moved kEdgeLabelInset R along the edge's
//     inward normal, R the object's bounding radius.
//   <g id="contacts">: <circle class="contact" data-contact="k" ...> at each contact's point, in
//     the inspect order.
//   <g id="forces">: <g class="force" data-contact="k" data-force="f"> for each contact whose
//     force exceeds kDrawnForce: an arrow (SvgWriter::Arrow) from the contact point along its
//     normal (into the object), F * f length units long: its <line> runs from the point to
//     the tip.
//   <g id="legend">: <text class="legend-scale">force arrows: F length units per |g_ext|</text>,
//     a reference <g class="legend-arrow" data-force="r"> F * r long, and the colour keys.
#pragma once

#include <string>
#include <string_view>

#include "regrasp/planner/inspect.h"
#include "regrasp/planner/scene.h"

namespace regrasp::formats {

/// Where a vertex label sits: this fraction of the way from the centre of gravity to its vertex.
inline constexpr double kVertexLabelInset = 0.8;
/// How far inside its edge an edge label sits: this fraction of the object's bounding radius.
inline constexpr double kEdgeLabelInset = 0.2;
/// Forces above this (units of |g_ext|) get an arrow; smaller ones are drawn as the contact dot
/// alone (the same threshold regrasp-plot uses).
inline constexpr double kDrawnForce = 1e-9;

/// The force arrow scale both pictures of `report` share, length units per unit of |g_ext|: the
/// largest value 1, 2 or 5 x 10^k at most 0.6 R / f_max, f_max the largest force of either grasp
/// (R the object's bounding radius); 0.6 R rounded so when no contact carries force.
double ForceArrowScale(const planner::Scene& scene, const planner::InspectReport& report);

/// The SVG document of `grasp` (the `which` grasp of `scene`: "start" or "goal", as built by
/// planner::InspectScene), `width_px` pixels wide, force arrows `force_scale` length units per
/// unit of |g_ext| (> 0). REGRASP_DEMAND: the grasp's joints and the scene's hand agree.
std::string GraspSvg(const planner::Scene& scene, const planner::GraspReport& grasp,
                     std::string_view which, double force_scale, double width_px = 640.0);

}  // namespace regrasp::formats
