// A node's moves (search.h): spokes, edge searches, contact-constrained families and re-closing
// a finger, and the description (CF, grasp condition) of the states they reach.
#include "search.h"

namespace regrasp::planner::detail {

Search::Description Search::Describe(const HandObjectState& s,
                                     const std::vector<contact::Contact>& contacts) const {
  Description d;
  d.cf = contact::ContactFormation::FromContacts(contacts, finder_.object().size(), sizes_);
  // Only touching contacts carry force (contact.h); the CF lists every contact within epsilon.
  const Eigen::Matrix3Xd W = mechanics::WrenchMatrix(TouchingOnly(contacts), s.X_WO.translation());
  d.grasp = mechanics::ClassifyGrasp(W, scene_.g_ext_W, finder_.object().BoundingRadius(),
                                     options_.lp_backend)
                .condition;
  // The thesis program's rejections.
  bool palm = false;
  for (const auto& c : contacts) palm = palm || c.hand_polygon == 0;
  bool coincides = false;
  for (const auto& f : contacts) {
    if (f.hand_polygon == 0) continue;
    for (const auto& p : contacts)
      if (p.hand_polygon == 0 && geometry::Distance(f.p_WC, p.p_WC) < finder_.options().epsilon)
        coincides = true;
  }
  d.legal = contacts.size() >= 3 && palm && !coincides && d.grasp != GraspCondition::kUnstable;
  return d;
}

HandObjectState Search::Root(const mechanics::GraspDef& grasp, const char* which) const {
  const mechanics::PlacementResult placed =
      mechanics::PlaceGrasp(hand_, finder_.object(), grasp, finder_.options().epsilon);
  if (!placed.ok()) throw base::InputError(std::string(which) + ": " + placed.message);
  return placed.state;
}

// +1 when closing finger `f` onto the object increases its joint 0, -1 otherwise (the rule of
// mechanics::PlaceGrasp: a finger closes from the limit farther from the object's direction).
double Search::ClosingSign(const HandObjectState& s, int f) const {
  const geometry::FingerDef& finger = hand_.def().fingers[f];
  const geometry::Vec2 p_P = hand_.def().palm.X_WP.Inverse() * s.X_WO.translation();
  const geometry::Vec2 d = p_P - finger.p_PoJ_P;
  const double phi = std::atan2(d.y, d.x);
  const double to_lower = std::abs(geometry::WrapAngle(phi - finger.lower_rad));
  const double to_upper = std::abs(geometry::WrapAngle(phi - finger.upper_rad));
  return to_lower >= to_upper ? 1.0 : -1.0;
}

std::optional<mechanics::StepResult> Search::Advance(const HandObjectState& s,
                                                     const std::vector<contact::Contact>* contacts,
                                                     const std::vector<double>& dir, double* step) {
  for (;;) {
    std::vector<double> q = s.joints_rad;
    for (std::size_t j = 0; j < q.size(); ++j) q[j] += *step * dir[j];
    mechanics::StepResult r;
    if (!hand_.WithinLimits(q)) {
      r.outcome = MotionOutcome::kJointLimit;
    } else {
      ++steps_;
      // Newton alone while a smaller step can still help; Ipopt (optionally) as the last resort.
      mechanics::StepOptions step_options = StepOptions(contacts);
      step_options.allow_ipopt =
          options_.ipopt_last_resort && 0.5 * *step < scene_.planner.min_step_rad;
      r = mechanics::QuasiStaticStep(hand_, finder_, scene_.g_ext_W, s, q, step_options);
    }
    if (r.outcome == MotionOutcome::kReached) return r;
    // The LP's verdicts are first-order: no smaller step changes them.
    if (r.outcome == MotionOutcome::kLostStability || r.outcome == MotionOutcome::kInadmissible)
      return std::nullopt;
    *step *= 0.5;  // illegal (pose failure, penetration, joint limit): halve
    if (*step < scene_.planner.min_step_rad) return std::nullopt;
  }
}

std::vector<std::vector<double>> Search::SpokeDirections() const {
  const std::size_t n = static_cast<std::size_t>(hand_.num_joints());
  std::vector<std::vector<double>> dirs;
  // The thesis' circle in the plane of the first two fingers' joint 0.
  for (int k = 0; k < scene_.planner.spokes; ++k) {
    const double a = 2.0 * geometry::kPi * k / scene_.planner.spokes;
    std::vector<double> dir(n, 0.0);
    dir[static_cast<std::size_t>(hand_.FirstJoint(0))] = std::cos(a);
    if (hand_.num_fingers() > 1) dir[static_cast<std::size_t>(hand_.FirstJoint(1))] = std::sin(a);
    dirs.push_back(std::move(dir));
  }
  if (scene_.planner.method == PlannerMethod::kThesis) return dirs;
  // Every other joint: +-e_j, and +-e_a +- e_b (normalised) for every pair with at least one
  // joint outside the circle's plane — a deterministic set that grows with the dimension.
  std::vector<bool> in_circle(n, false);
  in_circle[static_cast<std::size_t>(hand_.FirstJoint(0))] = true;
  if (hand_.num_fingers() > 1) in_circle[static_cast<std::size_t>(hand_.FirstJoint(1))] = true;
  for (std::size_t j = 0; j < n; ++j) {
    if (in_circle[j]) continue;
    for (double sign : {1.0, -1.0}) {
      std::vector<double> dir(n, 0.0);
      dir[j] = sign;
      dirs.push_back(std::move(dir));
    }
  }
  const double h = std::sqrt(0.5);
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b) {
      if (in_circle[a] && in_circle[b]) continue;
      for (double sa : {1.0, -1.0})
        for (double sb : {1.0, -1.0}) {
          std::vector<double> dir(n, 0.0);
          dir[a] = sa * h;
          dir[b] = sb * h;
          dirs.push_back(std::move(dir));
        }
    }
  return dirs;
}

std::optional<CfNode> Search::Spoke(const CfNode& node, int k, const std::vector<double>& dir) {
  HandObjectState s = node.state;
  std::vector<contact::Contact> contacts;  // at s, once a step has found them
  std::vector<HandObjectState> segment;
  double step = scene_.planner.step_rad;
  for (int accepted = 0; accepted < kMaxIncrementsPerMove && !OutOfTime(); ++accepted) {
    const std::optional<mechanics::StepResult> advanced =
        Advance(s, accepted > 0 ? &contacts : nullptr, dir, &step);
    if (!advanced) return std::nullopt;
    s = advanced->state;
    contacts = advanced->contacts;
    segment.push_back(s);
    const Description d = Describe(s, contacts);
    if (d.cf == node.cf && d.grasp == node.grasp) continue;
    if (!d.legal) return std::nullopt;
    return Child(node, d, s, "spoke " + std::to_string(k), std::move(segment));
  }
  return std::nullopt;
}

std::optional<CfNode> Search::EdgeSearch(const CfNode& node, int f, double sign) {
  const int g = 1 - f;
  const std::size_t jf = static_cast<std::size_t>(hand_.FirstJoint(f));
  const std::size_t jg = static_cast<std::size_t>(hand_.FirstJoint(g));
  const double close_f = ClosingSign(node.state, f);
  const double close_g = ClosingSign(node.state, g);
  const double step = scene_.planner.step_rad;
  HandObjectState s = node.state;
  std::vector<HandObjectState> segment;
  for (int accepted = 0; accepted < kMaxIncrementsPerMove && !OutOfTime(); ++accepted) {
    // 1. Pushing (sign +1): the compliant finger first yields by one step. Retreating (sign -1)
    //    needs no room.
    mechanics::StepResult r;
    r.state = s;
    std::vector<HandObjectState> part;
    if (sign > 0) {
      std::vector<double> q = s.joints_rad;
      q[jg] -= close_g * step;
      if (!hand_.WithinLimits(q)) return std::nullopt;
      ++steps_;
      r = mechanics::QuasiStaticStep(hand_, finder_, scene_.g_ext_W, s, q, StepOptions(nullptr));
      if (r.outcome != MotionOutcome::kReached || !Describe(r.state, r.contacts).legal)
        return std::nullopt;
      part.push_back(r.state);
    }
    // 2. The searching finger moves by one step (halving an illegal step).
    std::vector<double> dir(static_cast<std::size_t>(hand_.num_joints()), 0.0);
    dir[jf] = sign * close_f;
    double sub = step;
    const std::optional<mechanics::StepResult> advanced =
        Advance(r.state, sign > 0 ? &r.contacts : nullptr, dir, &sub);
    if (!advanced) return std::nullopt;
    r = *advanced;
    // Every state the search passes through must itself be a legal grasp (a trajectory sample).
    if (!Describe(r.state, r.contacts).legal) return std::nullopt;
    part.push_back(r.state);
    // 3. The compliant finger is placed back on the object, in steps of at most one step.
    const geometry::JointRange range = hand_.limits(static_cast<int>(jg));
    const double limit = close_g > 0 ? range.upper_rad : range.lower_rad;
    const mechanics::CloseResult closed =
        mechanics::CloseFinger(hand_, finder_.object(), r.state.X_WO, r.state.joints_rad, g,
                               r.state.joints_rad[jg], limit);
    if (closed.status != mechanics::CloseStatus::kTouched) return std::nullopt;
    const double from = r.state.joints_rad[jg];
    const int pieces =
        std::max(1, static_cast<int>(std::ceil(std::abs(closed.angle_rad - from) / step)));
    for (int i = 1; i <= pieces; ++i) {
      HandObjectState t = r.state;
      t.joints_rad[jg] =
          i == pieces ? closed.angle_rad : from + (closed.angle_rad - from) * i / pieces;
      // The object does not move while the finger closes in free space; each piece is a
      // trajectory sample and must hold the object by itself.
      if (i < pieces && !Describe(t, finder_.Find(t.X_WO, hand_.PolygonPoses(t.joints_rad))).legal)
        return std::nullopt;
      part.push_back(t);
    }
    s = part.back();
    segment.insert(segment.end(), part.begin(), part.end());
    const std::vector<contact::Contact> contacts =
        finder_.Find(s.X_WO, hand_.PolygonPoses(s.joints_rad));
    const Description d = Describe(s, contacts);
    if (d.cf == node.cf && d.grasp == node.grasp) continue;
    if (!d.legal) return std::nullopt;
    return Child(node, d, s, "edge " + std::to_string(f) + (sign > 0 ? "+" : "-"),
                 std::move(segment));
  }
  return std::nullopt;
}

std::vector<CfNode> Search::Expand(const CfNode& node) {
  std::vector<CfNode> children;
  if (node.grasp == GraspCondition::kForceClosure) {
    const std::vector<std::vector<double>> dirs = SpokeDirections();
    for (std::size_t k = 0; k < dirs.size(); ++k)
      if (auto c = Spoke(node, static_cast<int>(k), dirs[k])) children.push_back(std::move(*c));
  } else if (node.grasp == GraspCondition::kFormClosure && hand_.num_fingers() >= 2) {
    for (int f = 0; f < 2; ++f)
      for (double sign : {1.0, -1.0})
        if (auto c = EdgeSearch(node, f, sign)) children.push_back(std::move(*c));
  }
  if (scene_.planner.method == PlannerMethod::kThesis) return children;
  // Contact-constrained moves, in force and form closure alike.
  const std::vector<contact::Contact> contacts =
      finder_.Find(node.state.X_WO, hand_.PolygonPoses(node.state.joints_rad));
  for (const FamilyMove& move : FamilyMoves(node, contacts))
    for (double sign : {1.0, -1.0}) {
      if (OutOfTime()) return children;
      if (auto c = FollowFamily(node, contacts, move, sign)) children.push_back(std::move(*c));
    }
  for (int f = 0; f < hand_.num_fingers(); ++f)
    if (auto c = Reclose(node, contacts, f)) children.push_back(std::move(*c));
  return children;
}

void Search::SetTouching(CfNode* node) const {
  const std::vector<contact::Contact> touching =
      TouchingOnly(finder_.Find(node->state.X_WO, hand_.PolygonPoses(node->state.joints_rad)));
  node->touching.clear();
  for (const auto& c : touching) node->touching.push_back(contact::Features(c));
  std::sort(node->touching.begin(), node->touching.end());
  node->releasable = Releasable(node->state, touching);
}

std::vector<contact::FeatureKey> Search::Releasable(
    const HandObjectState& s, const std::vector<contact::Contact>& contacts) const {
  const double R = finder_.object().BoundingRadius();
  const std::vector<contact::Contact> touching = TouchingOnly(contacts);
  std::vector<contact::FeatureKey> keys;
  if (touching.size() < 4) return keys;
  for (std::size_t i = 0; i < touching.size(); ++i) {
    std::vector<contact::Contact> rest = touching;
    rest.erase(rest.begin() + static_cast<std::ptrdiff_t>(i));
    const Eigen::Matrix3Xd W = mechanics::WrenchMatrix(rest, s.X_WO.translation());
    if (mechanics::ClassifyGrasp(W, scene_.g_ext_W, R, options_.lp_backend).condition !=
        GraspCondition::kUnstable)
      keys.push_back(contact::Features(touching[i]));
  }
  std::sort(keys.begin(), keys.end());
  return keys;
}

namespace {

// Every `k`-element subset of `items`, in lexicographic order of positions.
std::vector<std::vector<int>> Combinations(const std::vector<int>& items, int k) {
  std::vector<std::vector<int>> combos;
  std::vector<int> pick;
  std::function<void(std::size_t)> choose = [&](std::size_t from) {
    if (static_cast<int>(pick.size()) == k) {
      combos.push_back(pick);
      return;
    }
    for (std::size_t i = from; i < items.size(); ++i) {
      pick.push_back(items[i]);
      choose(i + 1);
      pick.pop_back();
    }
  };
  choose(0);
  return combos;
}

// The contact sets a node's families keep: every touching contact, and (with four or more)
// every set less one (the released contact lifts off or the move stops).
std::vector<std::vector<contact::Contact>> KeptSets(const std::vector<contact::Contact>& touching) {
  std::vector<std::vector<contact::Contact>> sets = {touching};
  if (touching.size() >= 4)
    for (std::size_t i = 0; i < touching.size(); ++i) {
      std::vector<contact::Contact> less = touching;
      less.erase(less.begin() + static_cast<std::ptrdiff_t>(i));
      sets.push_back(std::move(less));
    }
  return sets;
}

}  // namespace

// The pins that cut a family to a curve, with their label: none, a roll about each palm
// vertex contact (its palm x held), and a slide (the object angle held).
std::vector<std::pair<mechanics::Pin, std::string>> Search::ObjectPins(
    const CfNode& node, const std::vector<contact::Contact>& kept) const {
  const geometry::Pose2 X_PW = hand_.def().palm.X_WP.Inverse();
  std::vector<std::pair<mechanics::Pin, std::string>> pins = {{{}, ""}};
  for (const auto& c : kept)
    if (c.hand_polygon == 0 && c.kind == contact::ContactKind::kVertexEdge)
      pins.push_back({{mechanics::PinKind::kVertexPalmX, c.object_feature,
                       (X_PW * (node.state.X_WO * finder_.object().vertex(c.object_feature))).x},
                      " roll " + std::to_string(c.object_feature)});
  pins.push_back({{mechanics::PinKind::kObjectAngle, 0, node.state.X_WO.angle_rad()}, " slide"});
  return pins;
}

// The contacts a node's families keep (KeptSets). Joints that move no kept contact are pinned;
// a family with more than one free direction is cut to a curve by at most one object pin (roll
// about a palm vertex, or slide at fixed angle) and joint pins (one finger moves while the others
// hold) — every combination, kept when it leaves exactly one free direction.
std::vector<Search::FamilyMove> Search::FamilyMoves(
    const CfNode& node, const std::vector<contact::Contact>& contacts) const {
  const std::vector<std::vector<contact::Contact>> sets = KeptSets(TouchingOnly(contacts));
  std::vector<FamilyMove> moves;
  for (std::size_t set = 0; set < sets.size(); ++set) {
    const std::vector<contact::Contact>& kept = sets[set];
    if (kept.size() < 3) continue;
    mechanics::FamilyDef base;
    base.kept = kept;
    std::vector<int> moving;  // joints that move some kept contact
    for (int j = 0; j < hand_.num_joints(); ++j) {
      bool moves_contact = false;
      for (const auto& c : kept)
        moves_contact = moves_contact ||
                        (c.hand_polygon >= j + 1 &&
                         hand_.FingerOfPolygon(c.hand_polygon) == hand_.FingerOfPolygon(j + 1));
      if (moves_contact)
        moving.push_back(j);
      else
        base.pins.push_back({mechanics::PinKind::kJoint, j, node.state.joints_rad[j]});
    }
    const std::string name = set == 0 ? "keep" : "release " + std::to_string(set - 1);
    const mechanics::ContactFamily family(hand_, finder_.object(), base);
    const Eigen::VectorXd z = family.ToZ(node.state);
    const int d = family.Dimension(z);
    if (d < 1) continue;
    if (d == 1) {
      moves.push_back({base, name});
      continue;
    }
    // Cut to a curve by d - 1 pins: at most one object pin and the rest moving joints held.
    const auto object_pins = ObjectPins(node, kept);
    for (std::size_t o = 0; o < object_pins.size(); ++o) {
      const int joint_pins = d - 1 - (o == 0 ? 0 : 1);
      if (joint_pins < 0 || joint_pins > static_cast<int>(moving.size())) continue;
      for (const auto& combo : Combinations(moving, joint_pins)) {
        mechanics::FamilyDef def = base;
        std::string label = name + object_pins[o].second;
        if (o > 0) def.pins.push_back(object_pins[o].first);
        for (int j : combo) {
          def.pins.push_back({mechanics::PinKind::kJoint, j, node.state.joints_rad[j]});
          label += " q" + std::to_string(j);
        }
        const mechanics::ContactFamily pinned(hand_, finder_.object(), def);
        if (pinned.Dimension(z) == 1) moves.push_back({std::move(def), std::move(label)});
      }
    }
  }
  return moves;
}

// Follows one family from the node (contact-constrained move): each increment predicts the next
// point of the curve (at most kFamilyIncrement of a step in any joint or object coordinate),
// corrects onto it, and hands its joint angles to the quasi-static step; the move goes on only
// while the mechanics follow the curve — the solved pose within 1e-6 (scaled length) of the
// family's and every kept contact touching. An increment whose pose solve fails or jumps
// (kPoseFailed, kDiscontinuous: e.g. a finger vertex swinging into the object) is halved down
// to min_step_rad. The move ends with a child where the CF or grasp condition changes, where a
// contact in the epsilon band comes to touch (the curve is solved to that point exactly), and
// where the mechanics leave the curve — a kept contact's force would turn negative and the
// object releases it: the child is the state the mechanics reached, with one contact fewer
// touching.
std::optional<CfNode> Search::FollowFamily(const CfNode& node,
                                           const std::vector<contact::Contact>& contacts_at_node,
                                           const FamilyMove& move, double sign) {
  const mechanics::ContactFamily family(hand_, finder_.object(), move.def);
  const double largest = kFamilyIncrement * scene_.planner.step_rad;
  Eigen::VectorXd z = family.ToZ(node.state);
  std::optional<Eigen::VectorXd> t = family.Tangent(z, nullptr, sign);
  if (!t) return std::nullopt;
  const std::string name = move.name + (sign > 0 ? "+" : "-");
  HandObjectState s = node.state;
  std::vector<contact::Contact> contacts = contacts_at_node;
  std::vector<HandObjectState> segment;
  double increment = largest;
  // Where letting go of a kept contact becomes possible (a flat finger's end whose force the
  // others can take over), the move ends: that node's release moves start there.
  const bool watch_release = move.def.kept.size() >= 4;
  std::vector<contact::FeatureKey> releasable;
  if (watch_release) releasable = Releasable(s, contacts);
  for (int accepted = 0; accepted < kMaxIncrementsPerMove && !OutOfTime();) {
    if (increment < scene_.planner.min_step_rad) {
      // No smaller increment follows the curve further: the next moves start at the last state
      // the mechanics reached on it.
      if (segment.empty()) return std::nullopt;
      return Child(node, Describe(s, contacts), s, name, std::move(segment));
    }
    const FamilyPoint point = NextOnFamily(family, move, z, *t, increment, contacts);
    if (point.kind == FamilyPoint::kHalve) {
      increment *= 0.5;
      continue;
    }
    if (point.kind == FamilyPoint::kStop) return std::nullopt;
    const std::optional<Eigen::VectorXd> next = point.z;
    const bool landed = point.landed;
    const HandObjectState target = family.FromZ(*next);
    if (!hand_.WithinLimits(target.joints_rad)) return std::nullopt;
    ++steps_;
    const mechanics::StepResult r = mechanics::QuasiStaticStep(
        hand_, finder_, scene_.g_ext_W, s, target.joints_rad, StepOptions(&contacts));
    if (r.outcome == MotionOutcome::kPoseFailed || r.outcome == MotionOutcome::kDiscontinuous) {
      increment *= 0.5;
      continue;
    }
    if (r.outcome != MotionOutcome::kReached) return std::nullopt;
    const Description d = Describe(r.state, r.contacts);
    if (!d.legal) return std::nullopt;
    const Eigen::VectorXd z_done = family.ToZ(r.state);
    const bool follows = OnFamily(move, *next, z_done, r.state);
    s = r.state;
    contacts = r.contacts;
    segment.push_back(s);
    ++accepted;
    // Off the curve: the object released a kept contact; the next moves start here.
    if (!follows || !(d.cf == node.cf) || d.grasp != node.grasp || landed)
      return Child(node, d, s, name, std::move(segment));
    if (watch_release) {
      std::vector<contact::FeatureKey> now = Releasable(s, contacts);
      const bool gained =
          !std::includes(releasable.begin(), releasable.end(), now.begin(), now.end());
      if (gained) return Child(node, d, s, name, std::move(segment));
      releasable = std::move(now);
    }
    z = z_done;
    t = family.Tangent(z, &*t);
    if (!t) return Child(node, d, s, name, std::move(segment));
    increment = std::min(largest, 2.0 * increment);
  }
  return std::nullopt;
}

// One predictor-corrector point of the family ahead of z along tangent t, at most `increment` in
// any coordinate. The corrected point must lie ahead along the tangent by a clear margin (no
// decision on the sign of a vanishing dot product); kHalve when it does not. A contact in the
// band that the curve would push into stops the curve where it touches (landed; kStop when
// that point cannot be solved or lies behind): landing well inside the touching tolerance, so
// that the pose solve (which lets a feature it does not keep penetrate by 1e-9 R at most)
// never meets a contact the curve crossed.
Search::FamilyPoint Search::NextOnFamily(const mechanics::ContactFamily& family,
                                         const FamilyMove& move, const Eigen::VectorXd& z,
                                         const Eigen::VectorXd& t, double increment,
                                         const std::vector<contact::Contact>& contacts) const {
  const double R = finder_.object().BoundingRadius();
  FamilyPoint point;
  std::optional<Eigen::VectorXd> next = family.Step(z, t, increment / t.cwiseAbs().maxCoeff());
  const double ahead = 1e-3 * increment;
  if (!next || (*next - z).cwiseAbs().maxCoeff() > 2.0 * increment || (*next - z).dot(t) <= ahead)
    return point;
  auto is_kept = [&](const contact::Contact& c) {
    for (const auto& k : move.def.kept)
      if (contact::Features(k) == contact::Features(c)) return true;
    return false;
  };
  const contact::Contact* deepest = nullptr;
  double deepest_gap = -1e-3 * contact::kTouchingTolerance * std::max(1.0, R);
  for (const auto& c : contacts) {
    if (is_kept(c)) continue;
    const double g = family.Gap(*next, c);
    if (g < deepest_gap) {
      deepest = &c;
      deepest_gap = g;
    }
  }
  if (deepest != nullptr) {
    const std::optional<Eigen::VectorXd> land = family.Land(*next, *deepest);
    if (!land || (*land - z).cwiseAbs().maxCoeff() > 2.0 * increment ||
        (*land - z).dot(t) <= ahead) {
      point.kind = FamilyPoint::kStop;
      return point;
    }
    next = land;
    point.landed = true;
  }
  point.kind = FamilyPoint::kNext;
  point.z = *next;
  return point;
}

// Whether the mechanics followed the curve to `reached` (family coordinates z_done): the
// object's pose within 1e-6 (scaled length) of the family's point `next` and every kept contact
// still touching.
bool Search::OnFamily(const FamilyMove& move, const Eigen::VectorXd& next,
                      const Eigen::VectorXd& z_done, const HandObjectState& reached) const {
  const double R = finder_.object().BoundingRadius();
  bool follows = (z_done.head<3>() - next.head<3>()).cwiseAbs().maxCoeff() <= 1e-6;
  const std::vector<geometry::Pose2> X_WH = hand_.PolygonPoses(reached.joints_rad);
  for (const auto& k : move.def.kept) {
    contact::Contact c = k;
    c.gap = mechanics::EvaluateGap(k, finder_.object(), reached.X_WO, hand_.polygon(k.hand_polygon),
                                   X_WH[k.hand_polygon])
                .gap;
    follows = follows && contact::Touching(c, R);
  }
  return follows;
}

// Re-close a finger that touches nothing (thesis §4.4's compliant placement as a move of its
// own): joint 0 sweeps toward the object until the finger touches; the object does not move, so
// every piece must hold it without that finger.
std::optional<CfNode> Search::Reclose(const CfNode& node,
                                      const std::vector<contact::Contact>& contacts, int f) {
  const double R = finder_.object().BoundingRadius();
  for (const auto& c : contacts)
    if (hand_.FingerOfPolygon(c.hand_polygon) == f && contact::Touching(c, R)) return std::nullopt;
  const std::size_t j = static_cast<std::size_t>(hand_.FirstJoint(f));
  const double close = ClosingSign(node.state, f);
  const geometry::JointRange range = hand_.limits(static_cast<int>(j));
  const mechanics::CloseResult closed = mechanics::CloseFinger(
      hand_, finder_.object(), node.state.X_WO, node.state.joints_rad, f, node.state.joints_rad[j],
      close > 0 ? range.upper_rad : range.lower_rad);
  if (closed.status != mechanics::CloseStatus::kTouched) return std::nullopt;
  const double from = node.state.joints_rad[j];
  if (closed.angle_rad == from) return std::nullopt;
  const int pieces = std::max(
      1, static_cast<int>(std::ceil(std::abs(closed.angle_rad - from) / scene_.planner.step_rad)));
  std::vector<HandObjectState> segment;
  for (int i = 1; i <= pieces; ++i) {
    HandObjectState t = node.state;
    t.joints_rad[j] =
        i == pieces ? closed.angle_rad : from + (closed.angle_rad - from) * i / pieces;
    if (!Describe(t, finder_.Find(t.X_WO, hand_.PolygonPoses(t.joints_rad))).legal)
      return std::nullopt;
    segment.push_back(t);
  }
  const HandObjectState& s = segment.back();
  const Description d = Describe(s, finder_.Find(s.X_WO, hand_.PolygonPoses(s.joints_rad)));
  if (!d.legal) return std::nullopt;
  return Child(node, d, s, "close " + std::to_string(f), std::move(segment));
}

}  // namespace regrasp::planner::detail
