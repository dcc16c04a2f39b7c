#pragma once
// The few TraCI commands `interplay calibrate --sumo` needs to script SUMO (the cut-in sweep): a
// client of SUMO's TraCI protocol over a loopback socket (SUMO started with --remote-port), so no
// SUMO library is linked. Protocol: https://sumo.dlr.de/docs/TraCI/Protocol.html

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace interplay::app {

class TraciClient {
 public:
  /// Connects to SUMO on 127.0.0.1:port, retrying until `timeout_s` has passed or `gave_up()`
  /// says SUMO has exited; throws std::runtime_error when it cannot.
  template <class GaveUp>
  TraciClient(int port, double timeout_s, GaveUp gave_up) {
    const int tries = static_cast<int>(timeout_s / 0.05);
    for (int k = 0; k < tries && !gave_up(); ++k)
      if (try_connect(port)) return;
    throw std::runtime_error("could not connect to SUMO's TraCI server on port " + std::to_string(port));
  }
  ~TraciClient();
  TraciClient(const TraciClient&) = delete;
  TraciClient& operator=(const TraciClient&) = delete;

  void step();                                                  ///< one simulation step
  void set_speed_mode(const std::string& vehicle, int mode);    ///< 0: no checks at all (keeps a commanded speed)
  void set_lane_change_mode(const std::string& vehicle, int mode);  ///< 0: no lane changes of its own, no safety checks
  void set_speed(const std::string& vehicle, double speed_mps);
  void change_lane(const std::string& vehicle, int lane_index, double duration_s);
  double speed(const std::string& vehicle);
  double lane_position(const std::string& vehicle);            ///< its front along its lane
  std::vector<std::string> vehicles();                          ///< ids of the vehicles in the network
  void close();                                                 ///< ends the simulation (SUMO exits)

  /// A free TCP port on loopback (bound and released: SUMO binds it next).
  static int free_port();

 private:
  bool try_connect(int port);
  // One command in one message; returns the bytes after the status response.
  std::string exchange(std::uint8_t command, const std::string& content);
  void set_vehicle(std::uint8_t variable, const std::string& vehicle, const std::string& typed_value);
  std::string get_vehicle(std::uint8_t variable, const std::string& vehicle);
  int fd_ = -1;
};

}  // namespace interplay::app
