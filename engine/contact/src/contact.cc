#include "regrasp/contact/contact.h"

namespace regrasp::contact {

std::string_view ToString(ContactKind kind) {
  switch (kind) {
    case ContactKind::kVertexEdge:
      return "vertex_edge";
    case ContactKind::kEdgeVertex:
      return "edge_vertex";
  }
  return "?";
}

}  // namespace regrasp::contact
