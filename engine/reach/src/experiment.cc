#include "regrasp/reach/experiment.h"

#include "regrasp/base/check.h"

namespace regrasp::reach {

std::string_view VariantName(Variant variant) {
  switch (variant) {
    case Variant::kUcu:
      return "ucu";
    case Variant::kFsu:
      return "fsu";
    case Variant::kUcb:
      return "ucb";
    case Variant::kFsb:
      return "fsb";
  }
  REGRASP_DEMAND_MSG(false, "unknown Variant " + std::to_string(static_cast<int>(variant)));
}

std::optional<Variant> ParseVariant(std::string_view name) {
  for (Variant v : {Variant::kUcu, Variant::kFsu, Variant::kUcb, Variant::kFsb})
    if (VariantName(v) == name) return v;
  return std::nullopt;
}

int ArmCount(Variant variant) {
  return variant == Variant::kUcb || variant == Variant::kFsb ? 2 : 1;
}

bool HasForcedSynergy(Variant variant) {
  return variant == Variant::kFsu || variant == Variant::kFsb;
}

std::string_view SearchMethodName(SearchMethod method) {
  switch (method) {
    case SearchMethod::kMicrobial:
      return "microbial";
    case SearchMethod::kCmaEs:
      return "cma-es";
  }
  REGRASP_DEMAND_MSG(false, "unknown SearchMethod " + std::to_string(static_cast<int>(method)));
}

std::optional<SearchMethod> ParseSearchMethod(std::string_view name) {
  for (SearchMethod m : {SearchMethod::kMicrobial, SearchMethod::kCmaEs})
    if (SearchMethodName(m) == name) return m;
  return std::nullopt;
}

}  // namespace regrasp::reach
