#include "regrasp/contact/contact_formation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <unordered_set>

namespace regrasp::contact {
namespace {

Contact VE(int hand_polygon, int object_vertex, int hand_edge) {
  Contact c;
  c.hand_polygon = hand_polygon;
  c.kind = ContactKind::kVertexEdge;
  c.object_feature = object_vertex;
  c.hand_feature = hand_edge;
  return c;
}

Contact EV(int hand_polygon, int object_edge, int hand_vertex) {
  Contact c = VE(hand_polygon, object_edge, hand_vertex);
  c.kind = ContactKind::kEdgeVertex;
  return c;
}

const std::vector<int> kThesisSizes = {4, 4, 4};  // palm and two rectangular links

std::string Cf(std::vector<Contact> contacts, int object_size = 7) {
  return ContactFormation::FromContacts(contacts, object_size, kThesisSizes).ToString();
}

// The docs/formats.md §2 example string: an edge on the palm, a case-two and a case-one contact.
TEST(ContactFormationTest, FormatsExampleString) {
  EXPECT_EQ(Cf({VE(0, 1, 2), VE(0, 2, 2), EV(1, 3, 1), VE(2, 5, 2)}),
            "P0:ee(e1) | P1:ev(e3,v1) | P2:ve(v5,e2)");
}

// Both ways an edge can be flush (two object vertices on one hand edge, two hand vertices on
// one object edge) and the mixed partial overlap all give ee.
TEST(ContactFormationTest, EdgeEdgeFromEveryPairing) {
  EXPECT_EQ(Cf({VE(1, 3, 2), VE(1, 4, 2)}), "P1:ee(e3)");
  EXPECT_EQ(Cf({EV(1, 3, 0), EV(1, 3, 1)}), "P1:ee(e3)");
  EXPECT_EQ(Cf({VE(1, 3, 2), EV(1, 3, 2)}), "P1:ee(e3)");  // v3 on hand edge 2, hand v2 on edge 3
  EXPECT_EQ(Cf({VE(1, 4, 2), EV(1, 3, 3)}), "P1:ee(e3)");  // v4 ends edge 3, hand v3 ends edge 2
}

// Edge wrap-around: vertices 6 and 0 of a heptagon bound edge 6.
TEST(ContactFormationTest, EdgeEdgeWrapsAround) {
  EXPECT_EQ(Cf({VE(0, 6, 2), VE(0, 0, 2)}), "P0:ee(e6)");
  EXPECT_EQ(Cf({EV(2, 1, 3), EV(2, 1, 0)}), "P2:ee(e1)");  // hand vertices 3 and 0 bound edge 3
}

// Contacts that share no edge pair stay separate elements, sorted.
TEST(ContactFormationTest, NonAdjacentStaySeparate) {
  EXPECT_EQ(Cf({VE(1, 5, 2), VE(1, 3, 2)}), "P1:ve(v3,e2),ve(v5,e2)");
  EXPECT_EQ(Cf({VE(1, 3, 2), VE(1, 4, 0)}), "P1:ve(v3,e2),ve(v4,e0)");       // different hand edges
  EXPECT_EQ(Cf({VE(1, 3, 2), VE(2, 4, 2)}), "P1:ve(v3,e2) | P2:ve(v4,e2)");  // different polygons
  EXPECT_EQ(Cf({EV(1, 2, 1), VE(1, 0, 0)}), "P1:ev(e2,v1),ve(v0,e0)");
}

// No contacts prints "none"; the count of touching polygons is per polygon, not per contact.
TEST(ContactFormationTest, EmptyAndCounts) {
  const auto empty = ContactFormation::FromContacts({}, 7, kThesisSizes);
  EXPECT_TRUE(empty.empty());
  EXPECT_EQ(empty.ToString(), "none");
  const std::vector<Contact> c = {VE(0, 1, 2), VE(0, 2, 2), VE(2, 5, 2)};
  const auto cf = ContactFormation::FromContacts(c, 7, kThesisSizes);
  EXPECT_EQ(cf.NumTouchingPolygons(), 2);
  EXPECT_EQ(cf.elements().size(), 2u);
}

// Equality and hash do not depend on the order contacts are listed in, and point, normal and
// gap do not enter the CF.
TEST(ContactFormationTest, EqualityIgnoresOrderAndGeometry) {
  std::vector<Contact> a = {VE(0, 1, 2), VE(0, 2, 2), EV(1, 3, 1), VE(2, 5, 2)};
  std::vector<Contact> b = a;
  std::reverse(b.begin(), b.end());
  b[0].p_WC = {1, 2};
  b[0].gap = 0.01;
  const auto cfa = ContactFormation::FromContacts(a, 7, kThesisSizes);
  const auto cfb = ContactFormation::FromContacts(b, 7, kThesisSizes);
  EXPECT_EQ(cfa, cfb);
  EXPECT_EQ(cfa.Hash(), cfb.Hash());
  EXPECT_EQ(std::hash<ContactFormation>{}(cfa), cfa.Hash());
  b.pop_back();
  EXPECT_NE(cfa, ContactFormation::FromContacts(b, 7, kThesisSizes));
}

// Over every CF of up to two single contacts on three polygons of a heptagon: equal strings
// exactly when equal CFs, and no two distinct CFs share a hash.
TEST(ContactFormationTest, StringAndHashAreInjectiveOnSmallUniverse) {
  std::vector<Contact> singles;
  for (int h = 0; h < 3; ++h)
    for (int f = 0; f < 7; ++f)
      for (int k = 0; k < 4; ++k) {
        singles.push_back(VE(h, f, k));
        singles.push_back(EV(h, f, k));
      }
  std::vector<ContactFormation> cfs;
  for (std::size_t i = 0; i < singles.size(); ++i)
    for (std::size_t j = i; j < singles.size(); j += 7)
      cfs.push_back(ContactFormation::FromContacts(std::vector<Contact>{singles[i], singles[j]}, 7,
                                                   kThesisSizes));
  std::sort(cfs.begin(), cfs.end(),
            [](const auto& a, const auto& b) { return a.elements() < b.elements(); });
  cfs.erase(std::unique(cfs.begin(), cfs.end()), cfs.end());
  std::unordered_set<std::string> strings;
  std::unordered_set<std::size_t> hashes;
  for (const auto& cf : cfs) {
    strings.insert(cf.ToString());
    hashes.insert(cf.Hash());
  }
  EXPECT_GT(cfs.size(), 1000u);
  EXPECT_EQ(strings.size(), cfs.size());
  EXPECT_EQ(hashes.size(), cfs.size());
}

}  // namespace
}  // namespace regrasp::contact
