#pragma once
// The SUMO world (`--world sumo`): every episode's traffic is Debian's `sumo`, run as a subprocess
// serving TraCI on a loopback port, on the network and the seed's flows as `export-sumo` writes
// them. The ego is put into it as SMARTS puts it (SMARTS_SUMO.md): a car it takes over stays in
// SUMO and is moved from outside, or a route-less vehicle is added with tau 4 s and decel 6 m/s²;
// either way, every step, moveToXY(keepRoute 0b010) and setSpeed. What SUMO's vehicles do is read
// back each step through one context subscription and mapped onto interplay's lane graph
// (World::step_external), so observation, prediction, planning, collisions and outcomes are
// interplay's.

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <vector>
#include <memory>
#include <string>

#include "interplay/sim/episode.hpp"

namespace interplay::app {

struct SumoWorldOptions {
  double connect_timeout_s = 30.0;  ///< for SUMO to start serving TraCI
  double answer_timeout_s = 60.0;   ///< for any one answer: longer is a hung SUMO
  bool keep_files = false;          ///< keep the network, routes and SUMO's logs (in `folder`)
  std::filesystem::path folder;     ///< where they go ("": a temporary folder, removed after)
};

/// One scenario's SUMO network, built once with netconvert, and the factory of its episodes'
/// traffic. Throws std::runtime_error with the install hint where `sumo` or `netconvert` is
/// missing, and with netconvert's log where it fails.
class SumoWorld {
 public:
  SumoWorld(std::shared_ptr<const sim::Scenario> scenario, SumoWorldOptions options = {});
  ~SumoWorld();
  SumoWorld(const SumoWorld&) = delete;
  SumoWorld& operator=(const SumoWorld&) = delete;

  /// Each call of the factory is one episode's SUMO (started by Episode::reset, stopped when the
  /// episode ends). The factory keeps this SumoWorld alive.
  static sim::ExternalTrafficFactory factory(std::shared_ptr<const SumoWorld> world);

  const std::filesystem::path& folder() const { return folder_; }
  const std::string& sumo_binary() const { return sumo_; }
  const std::string& junction() const { return junction_; }
  const SumoWorldOptions& options() const { return options_; }
  std::filesystem::path network() const;
  /// Wall time spent in TraCI exchanges (the SUMO step included) and steps, over every episode so
  /// far (interplay perf's share).
  double traci_seconds() const { return static_cast<double>(traci_ns_.load()) * 1e-9; }
  long traci_steps() const { return traci_steps_.load(); }
  /// A number for each episode's files, unique within this SumoWorld (its folder is its own).
  long next_episode() const { return episodes_++; }
  void add_traci_time(std::int64_t ns, long steps) const {
    traci_ns_ += ns;
    traci_steps_ += steps;
  }

 private:
  std::shared_ptr<const sim::Scenario> scenario_;
  SumoWorldOptions options_;
  std::filesystem::path folder_;
  bool remove_folder_ = false;
  std::string sumo_, junction_;
  mutable std::atomic<std::int64_t> traci_ns_{0};
  mutable std::atomic<long> traci_steps_{0};
  mutable std::atomic<long> episodes_{0};
};

class ChildProcess;
class TraciClient;

/// A sumo serving TraCI and the client connected to it.
struct SumoConnection {
  std::unique_ptr<ChildProcess> process;
  std::unique_ptr<TraciClient> client;
  SumoConnection();
  SumoConnection(SumoConnection&&) noexcept;
  SumoConnection& operator=(SumoConnection&&) noexcept;
  ~SumoConnection();
};

/// Starts sumo with `argv_for_port(port)` on a free loopback port, its output into `log`, and
/// connects. The routes SUMO loads must hold the vehicle type `marker` (with_marker_vtype): two
/// SUMOs started at once can race for one port, and a connection that reached the other one is
/// dropped (without ending that one) and the start retried on another port. Throws
/// std::runtime_error with SUMO's status and log when it does not start.
SumoConnection connect_sumo(const std::function<std::vector<std::string>(int port)>& argv_for_port, const std::filesystem::path& log,
                            const std::string& marker, double connect_timeout_s, double answer_timeout_s);

/// "sumo" missing: the one line that says how to install it.
std::string sumo_install_hint();

}  // namespace interplay::app
