#pragma once
// One episode: reset(seed) runs traffic for the scenario's warm-up and places the ego; step(plan)
// moves the world 0.1 s and reports what happened. Everything is recorded in the episode log.

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "interplay/sim/ego_model.hpp"
#include "interplay/sim/trajectory.hpp"
#include "interplay/sim/world.hpp"

namespace interplay::sim {

enum class EpisodeEvent { kNone, kReachedGoal, kCollision, kOffRoad, kTimeout };
const char* to_string(EpisodeEvent e);

struct EpisodeParams {
  WorldOptions world;
  EgoExecutionParams execution;

  template <class V>
  void visit(V& v) {
    v.section("world", world, "traffic stepping");
    v.section("execution", execution, "how the ego follows its plan");
  }
};

/// Every agent's state at one step.
struct EpisodeFrame {
  long step = 0;          ///< world step (0 = first step of the warm-up)
  double time_s = 0.0;
  bool ego_present = false;
  std::vector<AgentState> agents;  ///< ordered by id
  Trajectory plan;        ///< the ego plan executed in this step (empty when none)
};

struct EpisodeLog {
  std::uint64_t seed = 0;
  std::string scenario;
  std::vector<FlowRealisation> flows;
  std::vector<EpisodeFrame> frames;  ///< from the first step of the warm-up
  long ego_first_frame = -1;         ///< index of the frame where the ego appeared
  EpisodeEvent outcome = EpisodeEvent::kNone;
  long ego_steps = 0;                ///< steps since the ego appeared
  std::vector<AgentId> collided_with;
  long traffic_collisions = 0;       ///< traffic-vs-traffic contacts during the episode
};

/// FNV-1a over every recorded number (bit patterns): equal hashes mean identical episodes.
std::uint64_t hash_log(const EpisodeLog& log);

struct StepResult {
  bool done = false;
  EpisodeEvent event = EpisodeEvent::kNone;
};

/// Makes one episode's traffic in another simulator (the SUMO world); empty: the World's own.
using ExternalTrafficFactory = std::function<std::unique_ptr<ExternalTraffic>()>;

class Episode {
 public:
  /// With `external` the traffic is another simulator's (a new one per reset(), closed as soon as
  /// the episode ends): the World maps its vehicles onto the lanes every step, and the ego enters
  /// and is moved there as SMARTS does (SMARTS_SUMO.md).
  Episode(std::shared_ptr<const Scenario> scenario, EpisodeParams params = {}, ExternalTrafficFactory external = {});

  StepResult reset(std::uint64_t seed);
  /// A fork of a reset episode: its world (World::fork()) and its log so far, stepping on its
  /// own; stepped with the same plans it logs exactly what the original does. The interplay
  /// world only: std::logic_error for the SUMO world's (another process's state cannot be copied).
  Episode fork() const;
  /// The same with only the last `keep_frames` frames of the log (the history an observation
  /// needs, at least 1): a cheap branch for counterfactual data. Its ego_first_frame counts in
  /// the kept frames (0 when the ego appeared before them).
  Episode fork(std::size_t keep_frames) const;
  /// Executes the first step of `plan` through the execution model. Call only while !done().
  StepResult step(const Trajectory& plan);

  bool done() const { return done_; }
  /// Whether the traffic is another simulator's (the SUMO world).
  bool external() const { return static_cast<bool>(make_external_); }
  const World& world() const { return *world_; }
  World& world() { return *world_; }
  const EpisodeLog& log() const { return log_; }
  const Scenario& scenario() const { return *scenario_; }
  const EpisodeParams& params() const { return params_; }

 private:
  StepResult check_events();
  void record(const Trajectory* plan);
  void step_traffic();

  std::shared_ptr<const Scenario> scenario_;
  EpisodeParams params_;
  std::unique_ptr<World> world_;
  ExternalTrafficFactory make_external_;
  std::unique_ptr<ExternalTraffic> external_;
  EpisodeLog log_;
  bool done_ = true;
};

}  // namespace interplay::sim
