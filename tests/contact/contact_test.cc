#include "regrasp/contact/contact.h"

#include <gtest/gtest.h>

namespace regrasp::contact {
namespace {

// The kind names are the docs/formats.md §2 strings.
TEST(ContactTest, KindNamesMatchFormats) {
  EXPECT_EQ(ToString(ContactKind::kVertexEdge), "vertex_edge");
  EXPECT_EQ(ToString(ContactKind::kEdgeVertex), "edge_vertex");
}

// Contacts compare by value, all fields included.
TEST(ContactTest, ValueEquality) {
  Contact a;
  a.hand_polygon = 2;
  a.p_WC = {1, 2};
  Contact b = a;
  EXPECT_EQ(a, b);
  b.gap = 1e-9;
  EXPECT_NE(a, b);
}

}  // namespace
}  // namespace regrasp::contact
