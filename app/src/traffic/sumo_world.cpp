#include "traffic/sumo_world.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <numbers>
#include <stdexcept>

#include "interplay/sim/files.hpp"
#include "interplay/sim/rng.hpp"
#include "interplay/sim/sumo_export.hpp"
#include "interplay/sim/world.hpp"
#include "core/process.hpp"
#include "traffic/traci.hpp"

namespace interplay::app {

namespace fs = std::filesystem;

namespace {

// The flows' end: far beyond any episode (SMARTS runs SUMO "for a year"; the flows must end somewhere).
constexpr double kFlowsEnd_s = 36000.0;
// A context subscription this wide holds every vehicle of any scenario's network.
constexpr double kSubscriptionRange_m = 1.0e6;
// SMARTS's settings for the external vehicle it adds (sumo_traffic_simulation.py, _create_vehicle).
constexpr double kEgoTau_s = 4.0, kEgoDecel_mps2 = 6.0, kEgoHeight_m = 1.4;
constexpr int kKeepRouteFree = 0b010;  // moveToXY: the exact position, any lane of the network
constexpr const char* kAddedEgoId = "ego";

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream f(p);
  f << text;
  if (!f) throw std::runtime_error(p.string() + ": could not write it");
}

std::string log_tail(const fs::path& p) {
  std::string t;
  try {
    t = sim::read_file(p);
  } catch (const std::exception&) {
    return "";
  }
  if (t.size() > 600) t = "..." + t.substr(t.size() - 600);
  while (!t.empty() && (t.back() == '\n' || t.back() == ' ')) t.pop_back();
  return t;
}

// The first node of the exported network: a junction to hang the context subscription on.
std::string first_node(const std::string& nodes_xml) {
  const auto a = nodes_xml.find("<node id=\"");
  if (a == std::string::npos) throw std::runtime_error("export-sumo wrote no node");
  const auto b = nodes_xml.find('"', a + 10);
  return nodes_xml.substr(a + 10, b - (a + 10));
}

int sumo_seed(std::uint64_t seed) {
  // As calibrate --sumo runs a flow set: SUMO's seed is the episode's (SUMO takes an int).
  return seed <= 0x7fffffffULL ? static_cast<int>(seed) : static_cast<int>(sim::derive_seed(seed, 0x53554D4F) & 0x7fffffff);
}

class SumoTraffic final : public sim::ExternalTraffic {
 public:
  explicit SumoTraffic(std::shared_ptr<const SumoWorld> world) : world_(std::move(world)) {}

  ~SumoTraffic() override {
    if (client_) client_->close();
    client_.reset();
    process_.reset();  // killed and reaped
    if (!world_->options().keep_files && !routes_.empty()) {
      std::error_code ec;
      fs::remove(routes_, ec);
      fs::remove(log_, ec);
    }
  }

  void start(const sim::Scenario& sc, const std::vector<sim::FlowRealisation>& flows, std::uint64_t seed) override {
    seed_ = seed;
    // File names only: two episodes of one seed may run at once.
    const std::string tag = sc.name + "-" + std::to_string(seed) + "-" + std::to_string(world_->next_episode());
    routes_ = world_->folder() / (tag + ".rou.xml");
    log_ = world_->folder() / (tag + ".log");
    // The marker names this process and episode: a connection that reached another SUMO (a lost
    // race for the port) does not see it.
    const std::string marker = "interplay-" + std::to_string(getpid()) + "-" + tag;
    write_text(routes_, with_marker_vtype(sim::export_sumo(sc, flows, sc.name, kFlowsEnd_s).routes, marker));
    const std::string dt = std::to_string(sc.simulation.step_s);
    // SMARTS's load parameters (SumoTrafficSimulation._base_sumo_load_params), our seed.
    SumoConnection c = connect_sumo(
        [&](int port) {
          return std::vector<std::string>{world_->sumo_binary(), "--net-file", world_->network().string(), "--route-files", routes_.string(),
                                          "--remote-port", std::to_string(port), "--no-step-log", "true", "--no-warnings", "true", "--seed",
                                          std::to_string(sumo_seed(seed)), "--time-to-teleport", "-1", "--collision.check-junctions", "true",
                                          "--collision.action", "none", "--lanechange.duration", "3.0", "--step-length", dt,
                                          "--default.action-step-length", dt, "--begin", "0", "--end", "31536000"};
        },
        log_, marker, world_->options().connect_timeout_s, world_->options().answer_timeout_s);
    process_ = std::move(c.process);
    client_ = std::move(c.client);
    timed([&] { client_->subscribe_all(world_->junction(), kSubscriptionRange_m); }, 0);
  }

  std::vector<sim::ExternalVehicle> step() override {
    std::vector<sim::ExternalVehicle> out;
    timed([&] { out = client_->step_subscribed(); }, 1);
    ++steps_;
    return out;
  }

  void ego_joined(const sim::EgoState& ego, const std::string& taken_over, double length_m, double width_m) override {
    length_ = length_m;
    timed(
        [&] {
          if (!taken_over.empty()) {
            // SMARTS (comp-1) hijacks a trapped SUMO car: it stays in SUMO, route and size kept,
            // and is driven from outside from now on.
            ego_id_ = taken_over;
            client_->set_speed_mode(ego_id_, 0);
          } else {
            ego_id_ = kAddedEgoId;
            client_->add_vehicle(ego_id_, "");
            client_->set_tau(ego_id_, kEgoTau_s);
            client_->set_decel(ego_id_, kEgoDecel_mps2);
            client_->set_length(ego_id_, length_m);
            client_->set_width(ego_id_, width_m);
            client_->set_height(ego_id_, kEgoHeight_m);
            client_->set_speed_mode(ego_id_, 0);
          }
        },
        0);
    move_ego(ego);
  }

  void move_ego(const sim::EgoState& ego) override {
    // SUMO's reference point is the front bumper; its angle is in degrees, clockwise from north.
    const sim::Vec2 front = ego.pose.position + sim::unit_from_heading(ego.pose.heading_rad) * (0.5 * length_);
    double angle = 90.0 - ego.pose.heading_rad * (180.0 / std::numbers::pi);
    angle = std::fmod(angle + 720.0, 360.0);
    timed(
        [&] {
          client_->move_to_xy(ego_id_, "", -1, front.x, front.y, angle, kKeepRouteFree);
          client_->set_speed(ego_id_, ego.speed_mps);
        },
        0);
  }

  std::string ego_id() const override { return ego_id_; }

 private:
  // Runs one exchange, timing it; a failure is reported with what SUMO's process and log say.
  template <class F>
  void timed(F&& f, long steps) {
    const auto t0 = std::chrono::steady_clock::now();
    try {
      f();
    } catch (const std::runtime_error& e) {
      const std::string state = process_ ? process_->status() : "not started";
      if (state == "running") process_->kill();  // hung: nothing is left running
      throw std::runtime_error(std::string(e.what()) + " (SUMO " + (state == "running" ? "hung and was killed" : state) + " at step " +
                               std::to_string(steps_) + " of seed " + std::to_string(seed_) + ")" +
                               [&] {
                                 const std::string t = log_tail(log_);
                                 return t.empty() ? std::string() : "; its log: " + t;
                               }());
    }
    world_->add_traci_time(std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0).count(), steps);
  }

  std::shared_ptr<const SumoWorld> world_;
  std::unique_ptr<ChildProcess> process_;
  std::unique_ptr<TraciClient> client_;
  fs::path routes_, log_;
  std::uint64_t seed_ = 0;
  long steps_ = 0;
  std::string ego_id_;
  double length_ = 4.0;
};

}  // namespace

SumoConnection::SumoConnection() = default;
SumoConnection::SumoConnection(SumoConnection&&) noexcept = default;
SumoConnection& SumoConnection::operator=(SumoConnection&&) noexcept = default;
SumoConnection::~SumoConnection() = default;

SumoConnection connect_sumo(const std::function<std::vector<std::string>(int port)>& argv_for_port, const fs::path& log,
                            const std::string& marker, double connect_timeout_s, double answer_timeout_s) {
  // A port taken between free_port() and SUMO's bind makes SUMO exit at once, or this client
  // reach the SUMO that took it: try another port.
  std::string why;
  for (int attempt = 0; attempt < 5; ++attempt) {
    SumoConnection c;
    const int port = TraciClient::free_port();
    c.process = std::make_unique<ChildProcess>(argv_for_port(port), log, sumo_environment());
    try {
      c.client = std::make_unique<TraciClient>(port, connect_timeout_s, [&] { return !c.process->running(); });
      c.client->set_answer_timeout(answer_timeout_s);
      if (c.client->has_vehicle_type(marker)) return c;
      c.client->disconnect();  // another run's SUMO: leave it be
      why = "SUMO lost its port to another SUMO five times";
    } catch (const std::runtime_error&) {
      why = "SUMO did not start (" + c.process->status() + "): " + log_tail(log);
    }
  }
  throw std::runtime_error(why);
}

std::string sumo_install_hint() {
  return "the SUMO world needs Eclipse SUMO's sumo and netconvert on PATH: apt-get install sumo (scripts/setup installs it)";
}

SumoWorld::SumoWorld(std::shared_ptr<const sim::Scenario> scenario, SumoWorldOptions options)
    : scenario_(std::move(scenario)), options_(std::move(options)) {
  sumo_ = find_on_path("sumo");
  const std::string netconvert = find_on_path("netconvert");
  if (sumo_.empty() || netconvert.empty()) throw std::runtime_error(sumo_install_hint());
  if (options_.folder.empty()) {
    // mkdtemp's template: it replaces the six X with a unique name.
    std::string t = (fs::temp_directory_path() / "interplay-sumo-XXXXXX").string();
    if (!mkdtemp(t.data())) throw std::runtime_error("could not make a temporary folder for SUMO's files");
    folder_ = t;
    remove_folder_ = !options_.keep_files;
  } else {
    folder_ = options_.folder;
    fs::create_directories(folder_);
  }
  const sim::World w(scenario_, 0);
  const sim::SumoExport x = sim::export_sumo(*scenario_, w.flows(), scenario_->name, kFlowsEnd_s);
  const std::string& n = scenario_->name;
  write_text(folder_ / (n + ".nod.xml"), x.nodes);
  write_text(folder_ / (n + ".edg.xml"), x.edges);
  write_text(folder_ / (n + ".con.xml"), x.connections);
  if (build_sumo_network(netconvert, folder_, n) != 0)
    throw std::runtime_error(n + ": netconvert failed on the exported network: " + log_tail(folder_ / "netconvert.log"));
  junction_ = first_node(x.nodes);
}

SumoWorld::~SumoWorld() {
  if (remove_folder_) {
    std::error_code ec;
    fs::remove_all(folder_, ec);
  }
}

fs::path SumoWorld::network() const { return folder_ / (scenario_->name + ".net.xml"); }

sim::ExternalTrafficFactory SumoWorld::factory(std::shared_ptr<const SumoWorld> world) {
  return [world] { return std::make_unique<SumoTraffic>(world); };
}

}  // namespace interplay::app
