// Exact brute-force reference for the contact definition (see reference_contacts.h).
#include "reference_contacts.h"

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <tuple>

namespace regrasp::contact::exact_reference {
namespace {

using geometry::Vec2;
using K = CGAL::Exact_predicates_exact_constructions_kernel;
using FT = K::FT;
using EPoint = K::Point_2;
using ESegment = K::Segment_2;

using Key = std::tuple<int, int, int, int>;  // (hand_polygon, kind, object_feature, hand_feature)

Key KeyOf(int hand_polygon, ContactKind kind, int object_feature, int hand_feature) {
  return {hand_polygon, static_cast<int>(kind), object_feature, hand_feature};
}

int Wrap(int i, int n) { return ((i % n) + n) % n; }

// An exact signed distance c / sqrt(L): c = cross(q - a, b - a), L = |b - a|^2 (> 0).
struct ExactSignedDistance {
  FT c;
  FT L;
  double Approx() const { return CGAL::to_double(c) / std::sqrt(CGAL::to_double(L)); }
};

// Sign of (c1 / sqrt(L1)) - (c2 / sqrt(L2)), exactly, without square roots: the signs of the
// numerators decide unless they agree; then c1^2 L2 against c2^2 L1 (reversed when negative).
int Compare(const ExactSignedDistance& x, const ExactSignedDistance& y) {
  const int sx = static_cast<int>(CGAL::sign(x.c));
  const int sy = static_cast<int>(CGAL::sign(y.c));
  if (sx != sy) return sx < sy ? -1 : 1;
  if (sx == 0) return 0;
  const FT lhs = x.c * x.c * y.L;
  const FT rhs = y.c * y.c * x.L;
  int cmp = lhs < rhs ? -1 : (rhs < lhs ? 1 : 0);
  return sx > 0 ? cmp : -cmp;
}

// Exact cross(q - a, b - a): positive when q is on the right of a->b (outside a CCW polygon).
FT Cross(const EPoint& q, const EPoint& a, const EPoint& b) {
  return (q.x() - a.x()) * (b.y() - a.y()) - (q.y() - a.y()) * (b.x() - a.x());
}

// Exact separating-axis value of edge `edge` of polygon `a` against the vertices of `b`.
ExactSignedDistance EdgeSeparationExact(const std::vector<EPoint>& a, int edge,
                                        const std::vector<EPoint>& b) {
  const EPoint& p0 = a[edge];
  const EPoint& p1 = a[Wrap(edge + 1, static_cast<int>(a.size()))];
  FT best = Cross(b[0], p0, p1);
  for (size_t k = 1; k < b.size(); ++k) {
    FT c = Cross(b[k], p0, p1);
    if (c < best) best = c;
  }
  return {best, CGAL::squared_distance(p0, p1)};
}

double MaxAbsCoordinate(std::span<const Vec2> v, double m) {
  for (const Vec2& p : v) m = std::max({m, std::abs(p.x), std::abs(p.y)});
  return m;
}

std::string Describe(const char* what, int hand_polygon, int a, int b, double d, double eps) {
  std::ostringstream os;
  os.precision(17);
  os << what << " (hand polygon " << hand_polygon << ", " << a << ", " << b << "): distance " << d
     << " vs epsilon " << eps;
  return os.str();
}

class Reference {
 public:
  Reference(std::span<const Vec2> object_W, std::span<const std::vector<Vec2>> hands_W,
            double epsilon, double tolerance)
      : object_W_(object_W),
        hands_W_(hands_W),
        eps_(epsilon),
        tol_(tolerance),
        eps2_(FT(epsilon) * FT(epsilon)) {
    double m = 0.0;
    m = MaxAbsCoordinate(object_W, m);
    for (const auto& h : hands_W) m = MaxAbsCoordinate(h, m);
    // The double filter's own error is a few ulp of the coordinates (~1e-15 relative); a
    // margin of 1e-7 relative (plus a sliver of epsilon) can only send extra pairs to the exact
    // test, never drop a pair the exact test would accept.
    margin_ = 1e-7 * m + 1e-7 * epsilon;
    for (const Vec2& p : object_W) object_E_.emplace_back(p.x, p.y);
  }

  ReferenceResult Run() {
    for (int k = 0; k < static_cast<int>(hands_W_.size()); ++k) RunPolygon(k);
    std::sort(result_.contacts.begin(), result_.contacts.end(), Less);
    std::sort(result_.candidates.begin(), result_.candidates.end(), Less);
    return std::move(result_);
  }

 private:
  static bool Less(const ReferenceContact& x, const ReferenceContact& y) {
    return KeyOf(x.hand_polygon, x.kind, x.object_feature, x.hand_feature) <
           KeyOf(y.hand_polygon, y.kind, y.object_feature, y.hand_feature);
  }

  void Flag(Ambiguity a, std::string detail) {
    if (result_.ambiguity != Ambiguity::kNone) return;
    result_.ambiguity = a;
    result_.ambiguity_detail = std::move(detail);
  }

  // dist(p, [a, b]) < epsilon, exactly; flags a distance within the tolerance of epsilon.
  bool Within(const Vec2& p, const Vec2& a, const Vec2& b, const EPoint& ep, const EPoint& ea,
              const EPoint& eb, const char* what, int k, int i, int j) {
    const double d = ReferencePointSegmentDistance(p, a, b);
    if (std::abs(d - eps_) < tol_) Flag(Ambiguity::kNearEpsilon, Describe(what, k, i, j, d, eps_));
    if (d >= eps_ + margin_) return false;
    return CGAL::squared_distance(ep, ESegment(ea, eb)) < eps2_;
  }

  ReferenceContact Make(int k, ContactKind kind, int object_feature, int hand_feature,
                        const std::vector<EPoint>& hand_E) const {
    const auto& H = hands_W_[k];
    const int n = static_cast<int>(object_W_.size());
    const int m = static_cast<int>(H.size());
    ReferenceContact c;
    c.hand_polygon = k;
    c.kind = kind;
    c.object_feature = object_feature;
    c.hand_feature = hand_feature;
    if (kind == ContactKind::kVertexEdge) {
      const int e = hand_feature, e1 = Wrap(e + 1, m);
      c.p_WC = object_W_[object_feature];
      const Vec2 d = H[e1] - H[e];
      c.n_C_W = Vec2(d.y, -d.x) / std::hypot(d.x, d.y);  // hand edge's outward normal
      ExactSignedDistance s{Cross(object_E_[object_feature], hand_E[e], hand_E[e1]),
                            CGAL::squared_distance(hand_E[e], hand_E[e1])};
      c.gap = s.Approx();
    } else {
      const int e = object_feature, e1 = Wrap(e + 1, n);
      c.p_WC = H[hand_feature];
      const Vec2 d = object_W_[e1] - object_W_[e];
      c.n_C_W = Vec2(-d.y, d.x) / std::hypot(d.x, d.y);  // object edge's inward normal
      ExactSignedDistance s{Cross(hand_E[hand_feature], object_E_[e], object_E_[e1]),
                            CGAL::squared_distance(object_E_[e], object_E_[e1])};
      c.gap = s.Approx();
    }
    return c;
  }

  void RunPolygon(int k) {
    const auto& H = hands_W_[k];
    const auto& O = object_W_;
    const int n = static_cast<int>(O.size());
    const int m = static_cast<int>(H.size());
    std::vector<EPoint> hand_E;
    hand_E.reserve(m);
    for (const Vec2& p : H) hand_E.emplace_back(p.x, p.y);

    // Step 1: candidates.
    std::map<Key, ReferenceContact> candidates;
    for (int i = 0; i < n; ++i) {
      for (int e = 0; e < m; ++e) {
        const int e1 = Wrap(e + 1, m);
        if (Within(O[i], H[e], H[e1], object_E_[i], hand_E[e], hand_E[e1],
                   "object vertex / hand edge", k, i, e)) {
          candidates[KeyOf(k, ContactKind::kVertexEdge, i, e)] =
              Make(k, ContactKind::kVertexEdge, i, e, hand_E);
        }
      }
    }
    for (int j = 0; j < m; ++j) {
      for (int e = 0; e < n; ++e) {
        const int e1 = Wrap(e + 1, n);
        if (Within(H[j], O[e], O[e1], hand_E[j], object_E_[e], object_E_[e1],
                   "hand vertex / object edge", k, j, e)) {
          candidates[KeyOf(k, ContactKind::kEdgeVertex, e, j)] =
              Make(k, ContactKind::kEdgeVertex, e, j, hand_E);
        }
      }
    }
    for (const auto& [key, c] : candidates) result_.candidates.push_back(c);

    // Step 2: vertex-vertex groups.
    std::map<Key, int> membership;  // how many groups each candidate belongs to
    std::map<Key, bool> winners;
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < m; ++j) {
        const Vec2 dv = O[i] - H[j];
        const double d = std::hypot(dv.x, dv.y);
        if (std::abs(d - eps_) < tol_) {
          Flag(Ambiguity::kNearEpsilon, Describe("object vertex / hand vertex", k, i, j, d, eps_));
        }
        if (d >= eps_ + margin_) continue;
        if (!(CGAL::squared_distance(object_E_[i], hand_E[j]) < eps2_)) continue;

        // The four members in tie-break order: kVertexEdge before kEdgeVertex, then the lower
        // edge index.
        const int he0 = std::min(Wrap(j - 1, m), j), he1 = std::max(Wrap(j - 1, m), j);
        const int oe0 = std::min(Wrap(i - 1, n), i), oe1 = std::max(Wrap(i - 1, n), i);
        const Key members[4] = {
            KeyOf(k, ContactKind::kVertexEdge, i, he0), KeyOf(k, ContactKind::kVertexEdge, i, he1),
            KeyOf(k, ContactKind::kEdgeVertex, oe0, j), KeyOf(k, ContactKind::kEdgeVertex, oe1, j)};
        const ExactSignedDistance values[4] = {EdgeSeparationExact(hand_E, he0, object_E_),
                                               EdgeSeparationExact(hand_E, he1, object_E_),
                                               EdgeSeparationExact(object_E_, oe0, hand_E),
                                               EdgeSeparationExact(object_E_, oe1, hand_E)};
        ReferenceGroup g;
        g.hand_polygon = k;
        g.object_vertex = i;
        g.hand_vertex = j;
        int best = 0;
        for (int q = 0; q < 4; ++q) {
          // Each member is a candidate: dist(v, edge at h) <= |v - h| < epsilon, exactly.
          if (!candidates.count(members[q])) {
            throw std::logic_error("reference: a vertex-vertex group member is not a candidate");
          }
          g.values[q] = values[q].Approx();
          if (q > 0 && Compare(values[q], values[best]) > 0) best = q;  // strict: ties keep earlier
          ++membership[members[q]];
        }
        g.winner = best;
        winners[members[best]] = true;
        double sorted[4] = {g.values[0], g.values[1], g.values[2], g.values[3]};
        std::sort(sorted, sorted + 4);
        if (sorted[3] - sorted[2] < tol_) {
          std::ostringstream os;
          os.precision(17);
          os << "vertex-vertex group (hand polygon " << k << ", object vertex " << i
             << ", hand vertex " << j << "): top two separating-axis values " << sorted[3]
             << " and " << sorted[2];
          Flag(Ambiguity::kNearTie, os.str());
        }
        result_.groups.push_back(g);
      }
    }
    for (const auto& [key, count] : membership) {
      if (count > 1) {
        Flag(Ambiguity::kSharedGroup,
             "a candidate belongs to two vertex-vertex groups (an edge "
             "shorter than 2 epsilon)");
      }
    }
    for (const auto& [key, c] : candidates) {
      if (!membership.count(key) || winners.count(key)) result_.contacts.push_back(c);
    }
  }

  std::span<const Vec2> object_W_;
  std::span<const std::vector<Vec2>> hands_W_;
  double eps_;
  double tol_;
  FT eps2_;
  double margin_ = 0.0;
  std::vector<EPoint> object_E_;
  ReferenceResult result_;
};

}  // namespace

const char* ToString(Ambiguity ambiguity) {
  switch (ambiguity) {
    case Ambiguity::kNone:
      return "none";
    case Ambiguity::kNearEpsilon:
      return "near_epsilon";
    case Ambiguity::kNearTie:
      return "near_tie";
    case Ambiguity::kSharedGroup:
      return "shared_group";
  }
  return "?";
}

ReferenceResult ReferenceContacts(std::span<const Vec2> object_W,
                                  std::span<const std::vector<Vec2>> hands_W, double epsilon,
                                  double ambiguity_tolerance) {
  return Reference(object_W, hands_W, epsilon, ambiguity_tolerance).Run();
}

double ReferencePointSegmentDistance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 d = b - a;
  const Vec2 ap = p - a;
  double t = (ap.x * d.x + ap.y * d.y) / (d.x * d.x + d.y * d.y);
  t = std::clamp(t, 0.0, 1.0);
  const Vec2 r = ap - d * t;
  return std::hypot(r.x, r.y);
}

double ReferenceSeparation(std::span<const Vec2> a, std::span<const Vec2> b) {
  auto one_way = [](std::span<const Vec2> p, std::span<const Vec2> q) {
    double best = -std::numeric_limits<double>::infinity();
    const int n = static_cast<int>(p.size());
    for (int e = 0; e < n; ++e) {
      const Vec2 p0 = p[e], p1 = p[Wrap(e + 1, n)];
      const Vec2 d = p1 - p0;
      const double len = std::hypot(d.x, d.y);
      double worst = std::numeric_limits<double>::infinity();
      for (const Vec2& v : q) {
        const Vec2 r = v - p0;
        worst = std::min(worst, (r.x * d.y - r.y * d.x) / len);
      }
      best = std::max(best, worst);
    }
    return best;
  };
  return std::max(one_way(a, b), one_way(b, a));
}

}  // namespace regrasp::contact::exact_reference
