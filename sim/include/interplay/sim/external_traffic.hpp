#pragma once
// Traffic from another simulator (the SUMO world, app/src/sumo_world.*): it steps its own
// vehicles, with the ego placed in it from outside, and reports every vehicle back; the World maps
// them onto its lane graph, so the observation, the collision checks and the events stay
// interplay's.

#include <cstdint>
#include <string>
#include <vector>

#include "interplay/sim/ego_model.hpp"
#include "interplay/sim/geometry.hpp"

namespace interplay::sim {

struct Scenario;
struct FlowRealisation;

/// One traffic vehicle as the other simulator reports it after its step.
struct ExternalVehicle {
  std::string id;            ///< the other simulator's id (SUMO: "FLOW.N")
  Vec2 front;                ///< centre of the front bumper (SUMO's reference point)
  double heading_rad = 0.0;  ///< interplay's convention (from +x, counter-clockwise)
  double speed_mps = 0.0;
  double accel_mps2 = 0.0;
  double length_m = 5.0;
  double width_m = 2.0;
  std::string lane;          ///< its lane there ("" unknown); a hint where it names a lane of ours
};

/// One episode's traffic in another simulator. Episode calls start() once, step() once per world
/// step, and ego_joined() / move_ego() as SMARTS does (SMARTS_SUMO.md): the ego's new pose acts on
/// the next step. Any failure (the simulator died, hung or refused) is a std::runtime_error.
class ExternalTraffic {
 public:
  virtual ~ExternalTraffic() = default;
  /// Starts the episode: `flows` are the World's draws for `seed`.
  virtual void start(const Scenario& scenario, const std::vector<FlowRealisation>& flows, std::uint64_t seed) = 0;
  /// Advances one step and returns every vehicle there (the ego's own entry included or not).
  virtual std::vector<ExternalVehicle> step() = 0;
  /// The ego has appeared: `taken_over` is the id of the vehicle it took over ("" when it appeared
  /// at its start); `length_m` and `width_m` its body.
  virtual void ego_joined(const EgoState& ego, const std::string& taken_over, double length_m, double width_m) = 0;
  /// The ego's state after it executed its step.
  virtual void move_ego(const EgoState& ego) = 0;
  /// The id the ego has there (its entry in step()'s list is not traffic).
  virtual std::string ego_id() const = 0;
};

}  // namespace interplay::sim
