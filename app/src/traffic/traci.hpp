#pragma once
// The TraCI commands interplay needs to script SUMO (calibrate's cut-in sweep, the SUMO world): a
// client of SUMO's TraCI protocol over a loopback socket (SUMO started with --remote-port), so no
// SUMO library is linked. Protocol: https://sumo.dlr.de/docs/TraCI/Protocol.html

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "interplay/sim/external_traffic.hpp"

namespace interplay::app {

class TraciClient {
 public:
  /// Connects to SUMO on 127.0.0.1:port, retrying until `timeout_s` has passed or `gave_up()`
  /// says SUMO has exited; throws std::runtime_error when it cannot.
  template <class GaveUp>
  TraciClient(int port, double timeout_s, GaveUp gave_up) {
    const int tries = static_cast<int>(timeout_s / 0.005);  // SUMO listens within ~30 ms of its start
    for (int k = 0; k < tries && !gave_up(); ++k)
      if (try_connect(port)) return;
    throw std::runtime_error("could not connect to SUMO's TraCI server on port " + std::to_string(port));
  }
  ~TraciClient();
  TraciClient(const TraciClient&) = delete;
  TraciClient& operator=(const TraciClient&) = delete;

  void step();                                                  ///< one simulation step (no subscriptions)
  /// One simulation step; returns the vehicles of the context subscription (subscribe_all()),
  /// in SUMO's order, with SUMO's angle turned into interplay's heading.
  std::vector<sim::ExternalVehicle> step_subscribed();
  /// One context subscription around junction `junction` wide enough for the whole network:
  /// position (the front bumper), angle, speed, acceleration, length, width and lane of every
  /// vehicle, delivered with each step.
  void subscribe_all(const std::string& junction, double range_m);
  /// vehicle.add(id, routeID=route) with Python TraCI's defaults for the rest (type
  /// DEFAULT_VEHTYPE, depart now, departSpeed 0), as SMARTS adds an external vehicle.
  void add_vehicle(const std::string& vehicle, const std::string& route);
  void set_tau(const std::string& vehicle, double tau_s);
  void set_decel(const std::string& vehicle, double decel_mps2);
  void set_length(const std::string& vehicle, double m);
  void set_width(const std::string& vehicle, double m);
  void set_height(const std::string& vehicle, double m);
  /// moveToXY(id, edge, lane, x, y, angle in SUMO's degrees, keepRoute); x, y: the front bumper.
  void move_to_xy(const std::string& vehicle, const std::string& edge, int lane, double x, double y, double angle_deg, int keep_route);
  /// Fails every later exchange that waits longer than `seconds` for SUMO (a hung SUMO).
  void set_answer_timeout(double seconds);
  void set_speed_mode(const std::string& vehicle, int mode);    ///< 0: no checks at all (keeps a commanded speed)
  void set_lane_change_mode(const std::string& vehicle, int mode);  ///< 0: no lane changes of its own, no safety checks
  void set_speed(const std::string& vehicle, double speed_mps);
  void change_lane(const std::string& vehicle, int lane_index, double duration_s);
  double speed(const std::string& vehicle);
  double lane_position(const std::string& vehicle);            ///< its front along its lane
  std::vector<std::string> vehicles();                          ///< ids of the vehicles in the network
  /// Whether the SUMO at the other end loaded a vehicle type of this id. Two SUMOs started at once
  /// can race for one free port: the loser exits and its client reaches the winner. A marker type
  /// in each run's routes (sumo_marker_vtype()) tells whose SUMO a connection reached.
  bool has_vehicle_type(const std::string& type_id);
  /// Closes the socket without ending the simulation (a SUMO that is not ours).
  void disconnect();
  void close();                                                 ///< ends the simulation (SUMO exits)

  /// A free TCP port on loopback (bound and released: SUMO binds it next).
  static int free_port();

 private:
  bool try_connect(int port);
  // One command in one message; returns the bytes after the status response.
  std::string exchange(std::uint8_t command, const std::string& content);
  void set_vehicle(std::uint8_t variable, const std::string& vehicle, const std::string& typed_value);
  void set_double(std::uint8_t variable, const std::string& vehicle, double value);
  std::string get_vehicle(std::uint8_t variable, const std::string& vehicle);
  int fd_ = -1;
};

/// `routes` (a .rou.xml) with an unused vehicle type `marker` added: TraciClient::has_vehicle_type
/// then checks a connection reached the SUMO that loaded it.
std::string with_marker_vtype(const std::string& routes, const std::string& marker);

}  // namespace interplay::app
