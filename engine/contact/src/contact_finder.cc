#include "regrasp/contact/contact_finder.h"

#include <box2d/b2_distance.h>
#include <box2d/b2_math.h>
#include <box2d/b2_settings.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <tuple>

#include "regrasp/base/check.h"

namespace regrasp::contact {
namespace {

using geometry::ConvexPolygon;
using geometry::Pose2;
using geometry::Vec2;

// A polygon's outline in its own frame, cut into convex pieces Box2D can hold.
using Pieces = std::vector<std::vector<b2Vec2>>;

// Fan decomposition from vertex 0: piece k holds v0 and a run of consecutive vertices, at most
// b2_maxPolygonVertices in all. Each piece is convex (a sub-fan of a convex polygon) and their
// union is the polygon, so the smallest piece-to-piece distance is the polygon distance.
Pieces SplitForBox2D(const ConvexPolygon& polygon) {
  const int n = polygon.size();
  Pieces pieces;
  if (n <= b2_maxPolygonVertices) {
    pieces.emplace_back();
    for (const Vec2& v : polygon.vertices())
      pieces.back().emplace_back(static_cast<float>(v.x), static_cast<float>(v.y));
    return pieces;
  }
  constexpr int kRun = b2_maxPolygonVertices - 1;  // vertices after v0 in one piece
  for (int start = 1; start < n - 1; start += kRun - 1) {
    const int end = std::min(start + kRun - 1, n - 1);
    std::vector<b2Vec2> piece;
    piece.emplace_back(static_cast<float>(polygon.vertex(0).x),
                       static_cast<float>(polygon.vertex(0).y));
    for (int i = start; i <= end; ++i)
      piece.emplace_back(static_cast<float>(polygon.vertex(i).x),
                         static_cast<float>(polygon.vertex(i).y));
    pieces.push_back(std::move(piece));
    if (end == n - 1) break;
  }
  return pieces;
}

// Box2D transform of X_WA expressed relative to a world origin shift (keeps floats small).
b2Transform ToB2(const Pose2& X_WA, const Vec2& origin_W) {
  b2Transform xf;
  const Vec2 p = X_WA.translation() - origin_W;
  xf.p.Set(static_cast<float>(p.x), static_cast<float>(p.y));
  xf.q.s = static_cast<float>(X_WA.rotation().sin());
  xf.q.c = static_cast<float>(X_WA.rotation().cos());
  return xf;
}

// Distance between core shapes (no skin radius), Box2D GJK in float.
double PiecesDistance(const Pieces& a, const b2Transform& xa, const Pieces& b,
                      const b2Transform& xb) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& pa : a) {
    for (const auto& pb : b) {
      b2DistanceInput input;
      input.proxyA.Set(pa.data(), static_cast<int32>(pa.size()), 0.0f);
      input.proxyB.Set(pb.data(), static_cast<int32>(pb.size()), 0.0f);
      input.transformA = xa;
      input.transformB = xb;
      input.useRadii = false;
      b2SimplexCache cache;
      cache.count = 0;
      b2DistanceOutput output;
      b2Distance(&output, &cache, &input);
      best = std::min(best, static_cast<double>(output.distance));
    }
  }
  return best;
}

Vec2 OutwardNormal(std::span<const Vec2> poly, int edge) {
  const int n = static_cast<int>(poly.size());
  const Vec2 d = poly[(edge + 1) % n] - poly[edge];
  return geometry::Normalized(Vec2{d.y, -d.x});
}

using Key = std::tuple<ContactKind, int, int>;  // kind, object feature, hand feature

// The contacts between one object and one hand polygon, both in W (the header's definition).
void FeatureContacts(int hand_polygon, std::span<const Vec2> obj, std::span<const Vec2> hand,
                     double eps, std::vector<Contact>* out) {
  const int no = static_cast<int>(obj.size());
  const int nh = static_cast<int>(hand.size());
  std::set<Key> raw;
  for (int i = 0; i < no; ++i)
    for (int k = 0; k < nh; ++k)
      if (geometry::PointSegmentDistance(obj[i], hand[k], hand[(k + 1) % nh]) < eps)
        raw.emplace(ContactKind::kVertexEdge, i, k);
  for (int k = 0; k < nh; ++k)
    for (int i = 0; i < no; ++i)
      if (geometry::PointSegmentDistance(hand[k], obj[i], obj[(i + 1) % no]) < eps)
        raw.emplace(ContactKind::kEdgeVertex, i, k);

  // Point-to-point disambiguation (thesis §3.3, Fig. 3.5). Removals and choices are collected
  // first, so the result does not depend on the order groups are visited.
  std::set<Key> removed;
  std::set<Key> chosen;
  for (int i = 0; i < no; ++i) {
    for (int k = 0; k < nh; ++k) {
      if (geometry::Distance(obj[i], hand[k]) >= eps) continue;
      const Key group[4] = {
          {ContactKind::kVertexEdge, i, (k + nh - 1) % nh},
          {ContactKind::kVertexEdge, i, k},
          {ContactKind::kEdgeVertex, (i + no - 1) % no, k},
          {ContactKind::kEdgeVertex, i, k},
      };
      // Candidates in tie-break order: kVertexEdge first, then lower edge index.
      Key order[4] = {group[0], group[1], group[2], group[3]};
      std::sort(order, order + 4);
      double best_sep = -std::numeric_limits<double>::infinity();
      Key best = order[0];
      for (const Key& c : order) {
        const auto [kind, of, hf] = c;
        const double sep = kind == ContactKind::kVertexEdge
                               ? geometry::EdgeSeparation(hand, hf, obj)
                               : geometry::EdgeSeparation(obj, of, hand);
        if (sep > best_sep) {
          best_sep = sep;
          best = c;
        }
      }
      for (const Key& c : group) removed.insert(c);
      chosen.insert(best);
    }
  }
  std::set<Key> result;
  for (const Key& c : raw)
    if (!removed.count(c)) result.insert(c);
  result.insert(chosen.begin(), chosen.end());

  for (const auto& [kind, of, hf] : result) {
    Contact c;
    c.hand_polygon = hand_polygon;
    c.kind = kind;
    c.object_feature = of;
    c.hand_feature = hf;
    if (kind == ContactKind::kVertexEdge) {
      c.p_WC = obj[of];
      c.n_C_W = OutwardNormal(hand, hf);
      c.gap = geometry::SignedDistanceToLine(obj[of], hand[hf], hand[(hf + 1) % nh]);
    } else {
      c.p_WC = hand[hf];
      c.n_C_W = -OutwardNormal(obj, of);
      c.gap = geometry::SignedDistanceToLine(hand[hf], obj[of], obj[(of + 1) % no]);
    }
    out->push_back(c);
  }
}

}  // namespace

struct ContactFinder::Impl {
  ConvexPolygon object;
  std::vector<ConvexPolygon> hand_polygons;
  ContactOptions options;
  Pieces object_pieces;
  std::vector<Pieces> hand_pieces;
};

ContactFinder::ContactFinder(ConvexPolygon object, std::vector<ConvexPolygon> hand_polygons,
                             ContactOptions options)
    : impl_(std::make_unique<Impl>(
          Impl{std::move(object), std::move(hand_polygons), options, {}, {}})) {
  REGRASP_DEMAND(options.epsilon > 0.0 && std::isfinite(options.epsilon));
  impl_->object_pieces = SplitForBox2D(impl_->object);
  for (const ConvexPolygon& h : impl_->hand_polygons)
    impl_->hand_pieces.push_back(SplitForBox2D(h));
}

ContactFinder::~ContactFinder() = default;
ContactFinder::ContactFinder(ContactFinder&&) noexcept = default;
ContactFinder& ContactFinder::operator=(ContactFinder&&) noexcept = default;

const ContactOptions& ContactFinder::options() const { return impl_->options; }
const ConvexPolygon& ContactFinder::object() const { return impl_->object; }
const std::vector<ConvexPolygon>& ContactFinder::hand_polygons() const {
  return impl_->hand_polygons;
}

std::vector<Contact> ContactFinder::Find(const Pose2& X_WO, std::span<const Pose2> X_WH) const {
  const Impl& m = *impl_;
  REGRASP_DEMAND(X_WH.size() == m.hand_polygons.size());
  const double eps = m.options.epsilon;
  const Vec2 origin = X_WO.translation();
  const b2Transform xo = ToB2(X_WO, origin);
  const double r_obj = m.object.BoundingRadius();
  std::vector<Vec2> obj_W;  // computed on first use
  std::vector<Contact> contacts;
  for (std::size_t h = 0; h < m.hand_polygons.size(); ++h) {
    const ConvexPolygon& hand = m.hand_polygons[h];
    // Box2D prunes pairs clearly farther apart than epsilon. Its float GJK is accurate to a few
    // ulps of the coordinates involved, so the margin scales with them.
    const double scale =
        r_obj + hand.BoundingRadius() + geometry::Norm(X_WH[h].translation() - origin);
    const double margin = 1e-4 * scale;
    if (PiecesDistance(m.object_pieces, xo, m.hand_pieces[h], ToB2(X_WH[h], origin)) > eps + margin)
      continue;
    if (obj_W.empty()) obj_W = m.object.Transformed(X_WO);
    const std::vector<Vec2> hand_W = hand.Transformed(X_WH[h]);
    FeatureContacts(static_cast<int>(h), obj_W, hand_W, eps, &contacts);
  }
  return contacts;  // hand polygons in order, each sorted by (kind, object, hand feature)
}

double MaxPenetration(const ConvexPolygon& object, const Pose2& X_WO,
                      std::span<const ConvexPolygon> hand_polygons, std::span<const Pose2> X_WH) {
  REGRASP_DEMAND(hand_polygons.size() == X_WH.size());
  const std::vector<Vec2> obj_W = object.Transformed(X_WO);
  double deepest = 0.0;
  for (std::size_t h = 0; h < hand_polygons.size(); ++h) {
    const std::vector<Vec2> hand_W = hand_polygons[h].Transformed(X_WH[h]);
    deepest = std::max(deepest, -geometry::Separation(obj_W, hand_W));
  }
  return deepest;
}

}  // namespace regrasp::contact
