#include "regrasp/contact/contact_formation.h"

#include <algorithm>
#include <cstdint>
#include <optional>
#include <tuple>
#include <utility>

#include "regrasp/base/check.h"

namespace regrasp::contact {
namespace {

int Mod(int i, int n) { return ((i % n) + n) % n; }

// Object edges and hand edges a contact lies on or at the end of.
struct Incidence {
  int object_edges[2];
  int num_object_edges;
  int hand_edges[2];
  int num_hand_edges;
};

Incidence IncidenceOf(const Contact& c, int object_size, int hand_size) {
  if (c.kind == ContactKind::kVertexEdge)
    return {{Mod(c.object_feature - 1, object_size), c.object_feature}, 2, {c.hand_feature, -1}, 1};
  return {{c.object_feature, -1}, 1, {Mod(c.hand_feature - 1, hand_size), c.hand_feature}, 2};
}

bool Involves(const Incidence& x, int object_edge, int hand_edge) {
  const bool o = std::find(x.object_edges, x.object_edges + x.num_object_edges, object_edge) !=
                 x.object_edges + x.num_object_edges;
  const bool h = std::find(x.hand_edges, x.hand_edges + x.num_hand_edges, hand_edge) !=
                 x.hand_edges + x.num_hand_edges;
  return o && h;
}

// The (object edge, hand edge) pair both contacts involve, if any.
std::optional<std::pair<int, int>> SharedEdges(const Incidence& a, const Incidence& b) {
  for (int i = 0; i < a.num_object_edges; ++i)
    for (int k = 0; k < a.num_hand_edges; ++k)
      if (Involves(b, a.object_edges[i], a.hand_edges[k]))
        return std::make_pair(a.object_edges[i], a.hand_edges[k]);
  return std::nullopt;
}

}  // namespace

ContactFormation ContactFormation::FromContacts(std::span<const Contact> contacts, int object_size,
                                                std::span<const int> hand_polygon_sizes) {
  REGRASP_DEMAND(object_size >= 3);
  std::vector<Contact> sorted(contacts.begin(), contacts.end());
  std::sort(sorted.begin(), sorted.end(),
            [](const Contact& a, const Contact& b) { return Features(a) < Features(b); });
  ContactFormation cf;
  std::size_t begin = 0;
  while (begin < sorted.size()) {
    const int h = sorted[begin].hand_polygon;
    REGRASP_DEMAND(0 <= h && h < static_cast<int>(hand_polygon_sizes.size()));
    std::size_t end = begin;
    while (end < sorted.size() && sorted[end].hand_polygon == h) ++end;
    const int hand_size = hand_polygon_sizes[h];
    std::vector<Incidence> inc;
    for (std::size_t i = begin; i < end; ++i)
      inc.push_back(IncidenceOf(sorted[i], object_size, hand_size));
    std::vector<bool> used(end - begin, false);
    for (std::size_t a = 0; a < inc.size(); ++a) {
      for (std::size_t b = a + 1; b < inc.size() && !used[a]; ++b) {
        if (used[b]) continue;
        const auto shared = SharedEdges(inc[a], inc[b]);
        if (!shared) continue;
        cf.elements_.push_back({h, ElementalKind::kEe, shared->first, -1});
        for (std::size_t c = 0; c < inc.size(); ++c)
          if (Involves(inc[c], shared->first, shared->second)) used[c] = true;
      }
    }
    for (std::size_t i = 0; i < inc.size(); ++i) {
      if (used[i]) continue;
      const Contact& c = sorted[begin + i];
      cf.elements_.push_back(
          {h, c.kind == ContactKind::kVertexEdge ? ElementalKind::kVe : ElementalKind::kEv,
           c.object_feature, c.hand_feature});
    }
    begin = end;
  }
  std::sort(cf.elements_.begin(), cf.elements_.end());
  cf.elements_.erase(std::unique(cf.elements_.begin(), cf.elements_.end()), cf.elements_.end());
  return cf;
}

int ContactFormation::NumTouchingPolygons() const {
  int count = 0;
  for (std::size_t i = 0; i < elements_.size(); ++i)
    if (i == 0 || elements_[i].hand_polygon != elements_[i - 1].hand_polygon) ++count;
  return count;
}

std::string ContactFormation::ToString() const {
  if (elements_.empty()) return "none";
  std::string out;
  for (std::size_t i = 0; i < elements_.size(); ++i) {
    const ElementalContact& e = elements_[i];
    if (i == 0 || e.hand_polygon != elements_[i - 1].hand_polygon) {
      if (i > 0) out += " | ";
      out += "P" + std::to_string(e.hand_polygon) + ":";
    } else {
      out += ",";
    }
    switch (e.kind) {
      case ElementalKind::kEe:
        out += "ee(e" + std::to_string(e.object_feature) + ")";
        break;
      case ElementalKind::kEv:
        out +=
            "ev(e" + std::to_string(e.object_feature) + ",v" + std::to_string(e.hand_feature) + ")";
        break;
      case ElementalKind::kVe:
        out +=
            "ve(v" + std::to_string(e.object_feature) + ",e" + std::to_string(e.hand_feature) + ")";
        break;
    }
  }
  return out;
}

std::size_t ContactFormation::Hash() const {
  // FNV-1a over the fields: stable across runs and platforms.
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&h](std::int64_t v) {
    for (int b = 0; b < 8; ++b) {
      h ^= static_cast<std::uint64_t>(v >> (8 * b)) & 0xffu;
      h *= 1099511628211ull;
    }
  };
  for (const ElementalContact& e : elements_) {
    mix(e.hand_polygon);
    mix(static_cast<int>(e.kind));
    mix(e.object_feature);
    mix(e.hand_feature);
  }
  return static_cast<std::size_t>(h);
}

}  // namespace regrasp::contact
