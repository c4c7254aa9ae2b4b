// The planner's broadcast (lcmtypes/regrasp/*.lcm): every CF-tree node as it is created, then
// the trajectory of a found plan and the final status, on the channels of bus::Channels.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "regrasp/bus/bus.h"
#include "regrasp/planner/cf_tree.h"
#include "regrasp/planner/plan.h"

namespace regrasp::bus {

/// Microseconds since the Unix epoch, system clock (the utime of every message).
std::int64_t NowUtime();

class PlanPublisher {
 public:
  PlanPublisher(MessagePublisher& bus, Channels channels, std::string request_id);

  /// plan_node_t for a node entering tree 0 (start) or 1 (goal).
  void Node(int tree, const planner::CfNode& node);
  /// trajectory_t (when found) and the final plan_status_t.
  void Finish(const planner::Plan& plan);
  int nodes_published() const { return nodes_; }

 private:
  MessagePublisher& bus_;
  Channels channels_;
  std::string request_id_;
  int nodes_ = 0;
};

/// The state a plan_status_t reports (its STATE_* constants, in the same order).
enum class RequestState {
  kQueued,
  kRunning,
  kFound,
  kExhausted,
  kBudget,
  kError,
  kCancelled,
  kRefusedDuplicate,  // a second request with the id of one queued or running was refused
};

/// "queued", "running", "found", "exhausted", "budget", "error", "cancelled",
/// "refused_duplicate".
std::string_view ToString(RequestState state);

/// The RequestState of a plan_status_t.state value; nullopt for a value outside STATE_*.
std::optional<RequestState> RequestStateOf(std::int8_t lcm_state);

/// Found, exhausted, budget, error and cancelled end a request; queued, running and
/// refused_duplicate (which answers a duplicate, not the request already there) do not.
bool IsFinal(RequestState state);

/// How a client that has just published a request reads the statuses for its id, in arrival
/// order, beginning with the first after its publish (`regrasp request`). Several clients may
/// send the same id; the daemon answers a duplicate of a queued or running id with
/// refused_duplicate. The rule: a client whose first status for the id is refused_duplicate
/// sent the duplicate (its answer is refused_duplicate); any other client ignores
/// refused_duplicate and waits for the id's final status. (Ids are the only identity a status
/// carries: a client whose request is refused after it has heard the earlier request's statuses
/// takes that request's final status as its own. Unique ids avoid this; the default
/// "<scene>-<pid>" is one.)
class RequestFollower {
 public:
  /// Takes the state of the next status for the client's id; true when it is the answer.
  bool Add(RequestState state);
  /// The answer: a final state or refused_duplicate; nullopt while waiting.
  std::optional<RequestState> answer() const { return answer_; }

 private:
  bool heard_ = false;
  std::optional<RequestState> answer_;
};

/// What has been received about one request so far (PlanAssembler::Progress).
struct RequestProgress {
  /// plan_node_t messages received, per tree (every message counts, a repeated node id too).
  int nodes_start_tree = 0;
  int nodes_goal_tree = 0;
  /// A trajectory_t was received.
  bool trajectory = false;
  /// The latest plan_status_t's state and message; empty state until one arrives.
  std::optional<RequestState> state;
  std::string message;
  /// The node counts of the final status (plan_status_t.nodes_*_tree), 0 before it.
  int reported_nodes_start_tree = 0;
  int reported_nodes_goal_tree = 0;

  bool finished() const { return state.has_value() && IsFinal(*state); }
  /// Messages of a finished request that never arrived (0 before the final status): nodes the
  /// final status counts beyond those received, plus 1 for a found plan without its trajectory.
  /// Lost datagrams and LCM's silent subscription-queue drops both show here.
  int missing() const;
};

/// Rebuilds plans from the broadcast PlanPublisher sends (the inverse of PlanPublisher): feed it
/// every message from a bus, in arrival order, and ask for the plan of any request whose final
/// status has arrived. Used by regrasp-logger; not thread-safe (one caller, e.g. the thread that
/// runs MessageBus::Handle).
///
/// Messages are read from the plan channels of `channels`: PlanRequest (the request's scene
/// name, see AssembledPlan), PlanNode (counted per tree), PlanTrajectory (path and samples) and
/// PlanStatus. A request appears at its first message on any of them. The first final status
/// closes it: later messages for the same request id are counted in late() and otherwise
/// ignored. A refused_duplicate status (the daemon refusing a second request with the id) leaves
/// the request as it is: it stays open until its own final status.
///
/// Bytes on those channels that do not decode as their type, do not fill the message exactly,
/// or decode to values a plan cannot hold (an unknown enum value, a non-finite number, sample
/// joint counts that differ, a contact listed twice in one sample) are counted in
/// undecodable() and dropped: never an exception, so a bad sender cannot stop a logger. Array
/// counts are checked against the message length before anything is allocated.
class PlanAssembler {
 public:
  explicit PlanAssembler(Channels channels = {});

  /// Takes one message. Returns true when it was a well-formed message on one of the four plan
  /// channels (late ones included); false for other channels (cancel and heartbeat too) and for
  /// undecodable bytes.
  bool Add(const BusMessage& message);

  /// Every request id seen and not forgotten, in the order of its first message.
  std::vector<std::string> RequestIds() const;
  /// A final status (found, exhausted, budget, error, cancelled) has arrived for the request.
  /// False for an unknown id.
  bool Finished(const std::string& request_id) const;
  /// What has arrived for the request; nullopt for an unknown id.
  std::optional<RequestProgress> Progress(const std::string& request_id) const;

  /// The plan as the engine returned it, such that formats::PlanJson gives the engine's plan.json
  /// byte for byte apart from stats.method (wall_time_s is the status's elapsed_s, which
  /// PlanPublisher fills with stats.wall_time_s):
  ///  - status, message and stats from the final plan_status_t, except two stats it does not
  ///    carry: joint_path_rad is computed from the trajectory (the planner's sum, the same
  ///    double; 0 unless found) and method is "" (not recorded: the LCM types have no field for
  ///    it, and a new field would change their fingerprints and cut off every existing
  ///    subscriber and log);
  ///  - for found: scene, path and trajectory (joints, object pose, contacts with their forces)
  ///    from the trajectory_t. Contact::gap does not travel and is 0 (plan.json omits it);
  ///  - for exhausted and budget: no path or trajectory, and the scene name taken from the
  ///    request's plan_request_t (the `name` key of its scene_yaml) when that was received,
  ///    else the request id (which is the scene name for `regrasp plan`).
  /// nullopt when there is no plan to write: the id is unknown, the request is not finished,
  /// it ended in error or cancelled (planner::Plan has no such status; Progress() gives the
  /// state and message), or it was found but its trajectory never arrived.
  std::optional<planner::Plan> AssembledPlan(const std::string& request_id) const;

  /// The ids that became finished since the last call, in the order their final status came.
  std::vector<std::string> TakeNewlyFinished();
  /// Drops everything kept about the request (its trajectory can be large). A later message
  /// with the same id starts a new request.
  void Forget(const std::string& request_id);

  /// The request id of the last message Add took into a request (not late, not undecodable);
  /// "" when the last message was none. A logger keeps its bound on open requests with it.
  const std::string& last_request_id() const { return last_request_id_; }

  /// Messages on the plan channels that did not decode (see the class comment).
  long long undecodable() const { return undecodable_; }
  /// Well-formed messages for a request that had already finished (ignored).
  long long late() const { return late_; }

 private:
  struct Record {
    RequestProgress progress;
    /// From the plan_request_t's scene_yaml; empty when unknown.
    std::string request_scene;
    /// scene, path and trajectory from the trajectory_t; status, message, stats from the
    /// final status.
    planner::Plan plan;
  };
  Record& RecordFor(const std::string& request_id);

  Channels channels_;
  std::map<std::string, Record> records_;
  std::vector<std::string> order_;
  std::vector<std::string> newly_finished_;
  long long undecodable_ = 0;
  long long late_ = 0;
  std::string last_request_id_;
};

}  // namespace regrasp::bus
