// Contact formations (thesis §4.2). A CF lists, per hand polygon, its elemental contacts:
//   ve(vI,eK)  object vertex I on hand edge K (case one),
//   ev(eI,vK)  object edge I under hand vertex K (case two),
//   ee(eI)     object edge I flush on a hand edge: two contacts on one hand polygon that
//              involve object edge I and one hand edge K (ve of both ends of edge I on K, ev of
//              both ends of K on edge I, or one of each).
// Two configurations with the same set of elemental contacts are in the same CF. The readable
// string (docs/formats.md §2) lists hand polygons in order, e.g.
//   "P0:ee(e1) | P1:ev(e3,v1) | P2:ve(v5,e2)"
// with a polygon's elements sorted (ee, ev, ve; then indices) and joined by ",". Equal CFs give
// equal strings and equal strings mean equal CFs. A CF without contacts prints "none".
#pragma once

#include <compare>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "regrasp/contact/contact.h"

namespace regrasp::contact {

enum class ElementalKind { kEe, kEv, kVe };

struct ElementalContact {
  int hand_polygon = 0;
  ElementalKind kind = ElementalKind::kVe;
  /// Object vertex (kVe) or object edge (kEv, kEe).
  int object_feature = 0;
  /// Hand edge (kVe) or hand vertex (kEv); -1 for kEe (the object edge identifies it).
  int hand_feature = 0;

  auto operator<=>(const ElementalContact&) const = default;
};

class ContactFormation {
 public:
  ContactFormation() = default;
  /// Groups contacts into elemental contacts. `object_size` is the object's vertex count and
  /// `hand_polygon_sizes[h]` hand polygon h's, needed to tell which edge two vertices share.
  static ContactFormation FromContacts(std::span<const Contact> contacts, int object_size,
                                       std::span<const int> hand_polygon_sizes);

  /// Sorted, without duplicates.
  const std::vector<ElementalContact>& elements() const { return elements_; }
  bool empty() const { return elements_.empty(); }
  /// Number of hand polygons that touch the object.
  int NumTouchingPolygons() const;
  std::string ToString() const;
  std::size_t Hash() const;

  bool operator==(const ContactFormation&) const = default;

 private:
  std::vector<ElementalContact> elements_;
};

}  // namespace regrasp::contact

template <>
struct std::hash<regrasp::contact::ContactFormation> {
  std::size_t operator()(const regrasp::contact::ContactFormation& cf) const { return cf.Hash(); }
};
