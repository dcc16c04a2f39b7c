// `interplay calibrate`: interplay's traffic statistics over many drawn flow sets, without an ego,
// side by side with SUMO's on the same flows (`--sumo`, or a stored SUMO run with `--against`).

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "interplay/predictor/json_read.hpp"
#include "interplay/sim/config.hpp"
#include "interplay/sim/files.hpp"
#include "interplay/sim/hash.hpp"
#include "traffic/calibrate.hpp"
#include "commands.hpp"
#include "view/plot.hpp"
#include "core/process.hpp"
#include "traffic/sumo_world.hpp"
#include "traffic/traci.hpp"
#include "traffic/traffic_sets.hpp"
#include "interplay/sim/scenario.hpp"
#include "interplay/sim/sumo_export.hpp"
#include "interplay/sim/world.hpp"

namespace interplay::app {

namespace fs = std::filesystem;

namespace {

// How calibrate runs SUMO. "smarts": with SMARTS's load parameters
// (SumoTrafficSimulation._base_sumo_load_params; SMARTS_SUMO.md): --default.action-step-length
// (given at all, it switches SUMO to the ballistic update), --lanechange.duration 3,
// --time-to-teleport -1 and collision checks inside junctions. "plain": SUMO's defaults (Euler).
std::vector<std::string> sumo_mode_options(const std::string& mode, double dt, bool lane_change_duration) {
  if (mode == "plain") return {};
  std::vector<std::string> o{"--default.action-step-length", std::to_string(dt), "--time-to-teleport", "-1"};
  if (lane_change_duration) o.insert(o.end(), {"--lanechange.duration", "3.0"});
  return o;
}

std::string attribute(const std::string& line, const char* key) {
  const std::string k = std::string(" ") + key + "=\"";
  const auto a = line.find(k);
  if (a == std::string::npos) return "";
  const auto b = line.find('"', a + k.size());
  return line.substr(a + k.size(), b - a - k.size());
}

// SUMO's fcd-output as samples: "road_1" is interplay's "road/1"; internal lanes of a junction
// node (":centre_3_0") are connectors; other internal lanes (joins of continued roads) are left out
// unless `every_lane` (a sweep follows its cars everywhere).
std::vector<TrafficSample> read_fcd(const fs::path& file, const sim::Scenario& sc, bool every_lane = false) {
  std::istringstream in(sim::read_file(file));  // SUMO's fcd-output
  std::set<std::string> junctions;
  for (const auto& j : sc.network.junctions) junctions.insert(j.id);
  std::vector<TrafficSample> out;
  std::string line;
  double t = 0.0;
  while (std::getline(in, line)) {
    if (line.find("<timestep") != std::string::npos) {
      t = std::stod(attribute(line, "time"));
      continue;
    }
    if (line.find("<vehicle ") == std::string::npos) continue;
    TrafficSample s;
    s.t = t;
    s.vehicle = attribute(line, "id");
    const std::string lane = attribute(line, "lane");
    if (!lane.empty() && lane[0] == ':') {
      const std::string node = lane.substr(1, lane.find('_') - 1);
      if (!junctions.count(node) && !every_lane) continue;
      s.connector = true;
      s.lane = lane;
    } else {
      const auto u = lane.rfind('_');
      s.lane = lane.substr(0, u) + "/" + lane.substr(u + 1);
    }
    s.pos_m = std::stod(attribute(line, "pos"));
    s.speed_mps = std::stod(attribute(line, "speed"));
    const std::string acc = attribute(line, "acceleration");
    s.accel_mps2 = acc.empty() ? 0.0 : std::stod(acc);
    s.length_m = sc.traffic.vehicle.length_m;
    out.push_back(s);
  }
  return out;
}

// Up to n evenly spaced order statistics: a sample small enough to store, close enough for KS.
std::vector<double> thin(std::vector<double> v, std::size_t n) {
  std::sort(v.begin(), v.end());
  if (v.size() <= n) return v;
  std::vector<double> o;
  for (std::size_t i = 0; i < n; ++i) o.push_back(v[i * (v.size() - 1) / (n - 1)]);
  return o;
}

// A sample's empirical cumulative distribution as a line, up to `x_max` (the long tails of gaps
// would squeeze the part that matters into a corner).
Series ecdf(const std::string& label, std::vector<double> v, double x_max, std::array<double, 3> rgb) {
  Series s;
  s.label = label;
  s.rgb = rgb;
  std::sort(v.begin(), v.end());
  const double n = static_cast<double>(v.size());
  for (std::size_t i = 0; i < v.size() && v[i] <= x_max; ++i) {
    s.x.push_back(v[i]);
    s.y.push_back(static_cast<double>(i) / n);
    s.x.push_back(v[i]);
    s.y.push_back(static_cast<double>(i + 1) / n);
  }
  return s;
}

double quantile_of(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

// Whether SUMO's collision-output names both cars of a sweep.
bool sumo_collided(const fs::path& file, const std::string& x, const std::string& y) {
  if (!fs::exists(file)) return false;
  std::istringstream in(sim::read_file(file));
  std::string line;
  while (std::getline(in, line)) {
    if (line.find("<collision ") == std::string::npos) continue;
    const std::string a = attribute(line, "collider"), b = attribute(line, "victim");
    if ((a == x && b == y) || (a == y && b == x)) return true;
  }
  return false;
}

// The forced junction entry in SUMO, on the network already built in `dir`: one short SUMO run
// per offset. Runs where SUMO did not insert both cars at the start are left out (and counted).
std::optional<nlohmann::json> sumo_forced_entry(const std::string& sumo_bin, const std::string& netconvert_bin, const fs::path& dir,
                                                const sim::Scenario& sc, const std::string& mode) {
  const std::optional<ForcedEntryPlan> plan = plan_forced_entry(sc);
  if (!plan) return std::nullopt;
  Sweep sw;
  sw.name = "forced junction entry";
  sw.offset_unit = "s";
  sw.setup = plan->setup + "; SUMO: the forced car a Krauss car ignoring every foe (jmIgnoreFoeProb 1), both noise-free";
  // The forced car's movement sees its foes from anywhere (a network of its own for the sweep).
  write_file((dir / "sweep.con.xml").string(),
             forced_entry_sumo_connections(sim::read_file(dir / (sc.name + ".con.xml")), sc, *plan));
  const std::string net = (dir / "sweep.net.xml").string();
  if (build_sumo_network(netconvert_bin, dir, sc.name, dir / "sweep.con.xml", net, dir / "netconvert-sweep.log") != 0)
    throw std::runtime_error(sc.name + ": netconvert failed on the sweep's network: " + sim::read_file(dir / "netconvert-sweep.log"));
  int not_inserted = 0;
  for (const ForcedEntryPlan::Run& r : plan->runs) {
    char tag[32];
    std::snprintf(tag, sizeof tag, "sweep%+.2f", r.offset);
    const fs::path rou = dir / (std::string(tag) + ".rou.xml"), fcd = dir / (std::string(tag) + "-fcd.xml"),
                   coll = dir / (std::string(tag) + "-collisions.xml");
    const SumoForcedRun run = forced_entry_sumo_run(sc, *plan, r);
    write_file(rou.string(), run.routes);
    char end[32];
    std::snprintf(end, sizeof end, "%.1f", run.end_s);
    std::vector<std::string> args{sumo_bin, "-n", net, "-r", rou.string(), "--begin", "0", "--end", end, "--step-length",
                                  std::to_string(sc.simulation.step_s), "--fcd-output", fcd.string(), "--no-step-log", "true", "--collision.action",
                                  "warn", "--collision.check-junctions", "true", "--collision.mingap-factor", "0", "--collision-output", coll.string()};
    const std::vector<std::string> extra = sumo_mode_options(mode, sc.simulation.step_s, true);
    args.insert(args.end(), extra.begin(), extra.end());
    if (run_program(args, dir / (std::string(tag) + ".log"), sumo_environment()) != 0)
      throw std::runtime_error(sc.name + ": sumo failed on the forced-entry sweep (offset " + std::string(tag + 5) +
                               " s): " + sim::read_file(dir / (std::string(tag) + ".log")));
    const std::optional<SweepPoint> p =
        sumo_forced_entry_point(read_fcd(fcd, sc, true), sumo_collided(coll, kSumoForcedId, kSumoPriorityId), sc.simulation.step_s, r.offset, run);
    if (p) sw.points.push_back(*p);
    else ++not_inserted;
  }
  nlohmann::json j = sw.summary();
  j["not_inserted"] = not_inserted;
  return j;
}

// The forced junction entry in SUMO with the forcing car as SMARTS puts its ego in
// (SMARTS_SUMO.md): added without a route (tau 4 s, decel 6 m/s², the ego's size, no speed checks)
// and moved every step by moveToXY along the ego's lanes at the connector's limit, synced after
// SUMO's step as SMARTS does. It announces no approach at the junction's links, so the priority
// car sees it only once it is a leader on a lane it looks at. On the scenario's own network.
std::optional<nlohmann::json> sumo_forced_entry_smarts(const std::string& sumo_bin, const fs::path& dir, const sim::Scenario& sc,
                                                       const std::string& mode) {
  const std::optional<ForcedEntryPlan> plan = plan_forced_entry(sc);
  if (!plan) return std::nullopt;
  const sim::LaneGraph& g = sc.graph;
  const double dt = sc.simulation.step_s, length = sc.traffic.vehicle.length_m;
  Sweep sw;
  sw.name = "forced junction entry";
  sw.offset_unit = "s";
  sw.setup = plan->setup + "; SUMO: the forcing car a SMARTS ego (vehicle.add without a route, tau 4, decel 6, moveToXY every step)";
  // The forcing car's front along its lanes, t seconds after the start (as the SUMO car departs).
  const auto front_at = [&](double t) {
    double s = length + plan->v_forced * t;
    for (std::size_t k = 0; k < plan->forced_lanes.size(); ++k) {
      const double l = g.lane(plan->forced_lanes[k]).length_m();
      if (s <= l || k + 1 == plan->forced_lanes.size()) return g.pose_at(plan->forced_lanes[k], std::min(s, l));
      s -= l;
    }
    return sim::Pose2{};
  };
  int not_inserted = 0;
  for (const ForcedEntryPlan::Run& r : plan->runs) {
    char tag[40];
    std::snprintf(tag, sizeof tag, "smarts%+.2f", r.offset);
    const fs::path rou = dir / (std::string(tag) + ".rou.xml"), coll = dir / (std::string(tag) + "-collisions.xml"),
                   log = dir / (std::string(tag) + ".log");
    const SumoForcedRun run = forced_entry_sumo_run(sc, *plan, r, false);
    const std::string marker = "interplay-" + std::to_string(getpid()) + "-" + tag;
    write_file(rou.string(), with_marker_vtype(run.routes, marker));
    SweepPoint p;
    p.offset = r.offset;
    p.onset_s = std::nan("");
    bool prio_seen = false;
    {
      const auto argv = [&](int port) {
        std::vector<std::string> args{sumo_bin, "-n", (dir / (sc.name + ".net.xml")).string(), "-r", rou.string(), "--begin", "0", "--step-length",
                                      std::to_string(dt), "--remote-port", std::to_string(port), "--no-step-log", "true", "--collision.action", "warn",
                                      "--collision.check-junctions", "true", "--collision.mingap-factor", "0", "--collision-output", coll.string()};
        const std::vector<std::string> extra = sumo_mode_options(mode, dt, true);
        args.insert(args.end(), extra.begin(), extra.end());
        return args;
      };
      SumoConnection session;
      try {
        session = connect_sumo(argv, log, marker, 30.0, 60.0);
        TraciClient& c = *session.client;
        const auto move = [&](double t) {
          const sim::Pose2 f = front_at(t);
          double angle = 90.0 - f.heading_rad * 180.0 / 3.14159265358979323846;
          angle = std::fmod(angle + 720.0, 360.0);
          c.move_to_xy(kSumoForcedId, "", -1, f.position.x, f.position.y, angle, 0b010);
          c.set_speed(kSumoForcedId, plan->v_forced);
        };
        c.add_vehicle(kSumoForcedId, "");
        c.set_tau(kSumoForcedId, 4.0);
        c.set_decel(kSumoForcedId, 6.0);
        c.set_length(kSumoForcedId, sc.ego.length_m);
        c.set_width(kSumoForcedId, sc.ego.width_m);
        c.set_height(kSumoForcedId, 1.4);
        c.set_speed_mode(kSumoForcedId, 0);
        move(0.0);
        double last_v = std::nan("");
        const int steps = static_cast<int>(std::ceil(run.end_s / dt));
        for (int k = 1; k <= steps; ++k) {
          c.step();
          const double t = k * dt;
          const std::vector<std::string> ids = c.vehicles();
          if (std::count(ids.begin(), ids.end(), kSumoPriorityId)) {
            prio_seen = true;
            const double v = c.speed(kSumoPriorityId);
            if (std::isfinite(last_v)) {
              const double acc = (v - last_v) / dt;
              p.min_accel_mps2 = std::min(p.min_accel_mps2, acc);
              if (acc <= kOnsetAccel_mps2 && !std::isfinite(p.onset_s)) p.onset_s = run.t_prio_s - t;
            }
            last_v = v;
          } else if (prio_seen) {
            break;  // it has left
          }
          if (std::count(ids.begin(), ids.end(), kSumoForcedId)) move(t);
        }
        c.close();
        session.process->wait_exit(30.0);  // it writes its collision-output as it ends
      } catch (const std::runtime_error& e) {
        throw std::runtime_error(sc.name + ": SUMO's forced-entry sweep with a SMARTS ego failed (offset " + std::string(tag + 6) + " s): " +
                                 e.what() + "; sumo (" + (session.process ? session.process->status() : std::string("not started")) +
                                 "): " + sim::read_file(log));
      }
    }
    if (!prio_seen) {
      ++not_inserted;
      continue;
    }
    p.collision = sumo_collided(coll, kSumoForcedId, kSumoPriorityId);
    sw.points.push_back(p);
  }
  nlohmann::json j = sw.summary();
  j["not_inserted"] = not_inserted;
  j["forcing"] = "smarts-ego";
  return j;
}

// The cut-in in SUMO, on the scenario's network in `dir`: one SUMO run per gap, scripted over
// TraCI (the cutter keeps its speed and changes lanes when told, without safety checks; SUMO's
// lane change takes 3 s, --lanechange.duration). The follower's speed is read every step.
std::optional<nlohmann::json> sumo_cut_in(const std::string& sumo_bin, const fs::path& dir, const sim::Scenario& sc, const std::string& mode) {
  const std::optional<CutInPlan> plan = plan_cut_in(sc);
  if (!plan) return std::nullopt;
  const sim::Lane& lane = sc.graph.lane(plan->lane);
  const double dt = sc.simulation.step_s;
  Sweep sw;
  sw.name = "cut-in";
  sw.offset_unit = "m";
  sw.setup = plan->setup + "; SUMO: scripted over TraCI (speed mode 0, lane-change mode 0, --lanechange.duration 3), both noise-free";
  int not_inserted = 0;
  for (const double gap : plan->gaps) {
    char tag[32];
    std::snprintf(tag, sizeof tag, "cutin%02.0f", gap);
    const fs::path rou = dir / (std::string(tag) + ".rou.xml"), coll = dir / (std::string(tag) + "-collisions.xml"),
                   log = dir / (std::string(tag) + ".log");
    const std::string marker = "interplay-" + std::to_string(getpid()) + "-" + tag;
    write_file(rou.string(), with_marker_vtype(cut_in_sumo_routes(sc, *plan, gap), marker));
    const auto argv = [&](int port) {
      std::vector<std::string> args{sumo_bin, "-n", (dir / (sc.name + ".net.xml")).string(), "-r", rou.string(), "--begin", "0", "--step-length",
                                    std::to_string(dt), "--remote-port", std::to_string(port), "--lanechange.duration",
                                    std::to_string(plan->duration_s), "--no-step-log", "true", "--collision.action", "warn",
                                    "--collision.mingap-factor", "0", "--collision-output", coll.string()};
      const std::vector<std::string> extra = sumo_mode_options(mode, dt, false);
      args.insert(args.end(), extra.begin(), extra.end());
      return args;
    };
    SweepPoint p;
    p.offset = gap;
    p.onset_s = std::nan("");
    bool inserted = false;
    std::string failure, status;
    SumoConnection session;
    try {
      session = connect_sumo(argv, log, marker, 30.0, 60.0);
      TraciClient& c = *session.client;
      // Departures at t = 0 are in the network after the first step.
      for (int k = 0; k < 3 && !inserted; ++k) {
        c.step();
        const std::vector<std::string> ids = c.vehicles();
        inserted = std::count(ids.begin(), ids.end(), kSumoFollowerId) && std::count(ids.begin(), ids.end(), kSumoCutterId);
      }
      if (inserted) {
        c.set_speed_mode(kSumoCutterId, 0);
        c.set_lane_change_mode(kSumoCutterId, 0);
        c.set_speed(kSumoCutterId, plan->v);
        c.change_lane(kSumoCutterId, lane.index_on_road, 1000.0);
        double last_v = c.speed(kSumoFollowerId);
        for (int step = 0; step < plan->steps; ++step) {
          if (c.lane_position(kSumoCutterId) > lane.length_m() - 1.0) break;
          c.step();
          const std::vector<std::string> ids = c.vehicles();
          if (!std::count(ids.begin(), ids.end(), kSumoFollowerId) || !std::count(ids.begin(), ids.end(), kSumoCutterId)) break;
          const double v = c.speed(kSumoFollowerId);
          const double acc = (v - last_v) / dt;
          last_v = v;
          p.min_accel_mps2 = std::min(p.min_accel_mps2, acc);
          if (acc <= -1.0 && !std::isfinite(p.onset_s)) p.onset_s = (step + 1) * dt;
        }
      }
      c.close();
      if (!session.process->wait_exit(30.0)) failure = "SUMO did not end after the close";  // it writes its collision-output as it ends
      else if (session.process->status() != "exit status 0") failure = "SUMO ended with " + session.process->status();
    } catch (const std::runtime_error& e) {
      failure = e.what();
    }
    session = SumoConnection();  // a SUMO still running is killed
    if (!failure.empty())
      throw std::runtime_error(sc.name + ": SUMO's cut-in sweep failed (gap " + std::string(tag + 5) + " m): " +
                               failure + "; sumo: " + sim::read_file(log));
    if (!inserted) {
      ++not_inserted;
      continue;
    }
    p.collision = sumo_collided(coll, kSumoFollowerId, kSumoCutterId);
    sw.points.push_back(p);
  }
  nlohmann::json j = sw.summary();
  j["not_inserted"] = not_inserted;
  return j;
}

// calibrate's --set: traffic (traffic_sets.hpp) and world values, nothing else.
void check_calibrate_sets(const std::vector<std::string>& sets) {
  for (const std::string& a : sets)
    if (!is_traffic_assignment(a) && a.rfind("world.", 0) != 0)
      throw std::runtime_error("--set " + a + ": calibrate sets traffic and world values only: expected traffic.driver.KEY=VALUE, "
                               "traffic.vehicle.KEY=VALUE (interplay validate SCENARIO --params lists them) or world.KEY=VALUE "
                               "(interplay config run)");
}

// What SUMO is given for these flow sets: the network, the configuration and every flow set's
// routes with their vTypes, as one FNV-1a checksum. A stored SUMO run is compared only with a run
// whose SUMO input is the same: a changed scenario file, or a --set that the export writes (min
// gap, tau, sigma, accel, decel, speed factor, vehicle size), would make SUMO's side other traffic.
std::string sumo_input_checksum(const std::shared_ptr<const sim::Scenario>& sc, std::uint64_t first_seed, int flows,
                                double duration) {
  std::uint64_t h = sim::kFnvOffset;
  const auto add = [&h](const std::string& text) { h = sim::fnv1a64(text.data(), text.size(), h); };
  for (int k = 0; k < flows; ++k) {
    const sim::World world(sc, first_seed + static_cast<std::uint64_t>(k));
    const sim::SumoExport x = sim::export_sumo(*sc, world.flows(), sc->name, duration);
    if (k == 0) {
      add(x.nodes);
      add(x.edges);
      add(x.connections);
      add(x.config);
    }
    add(x.routes);
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

// `--set world.KEY=VALUE`: the simulator's options (run and bench's `world` section) for every
// world calibrate runs, the sweeps' included.
sim::WorldOptions world_sets(const std::vector<std::string>& sets) {
  sim::WorldOptions w;
  for (const std::string& a : sets)
    if (a.rfind("world.", 0) == 0) sim::apply_assignment(sim::describe(w), a.substr(6), "--set " + a);
  return w;
}

}  // namespace

void add_calibrate(CLI::App& cli, Commands& c) {
  struct Opts {
    std::vector<std::string> files;
    int flows = 100;
    std::uint64_t seed = 0;
    double sample_every_s = 1.0;
    bool sumo = false, movements = false;
    std::string against, out_dir, samples_dir, sumo_files, plots_dir, trajectories_dir, sumo_as = "smarts";
    std::vector<std::string> sets;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = cli.add_subcommand("calibrate", "traffic statistics without an ego over many drawn flow sets, beside SUMO's on the same flows");
  shipped_data(cmd->add_option("scenarios", o->files, "scenario files (default: the three paper scenarios)"));
  cmd->add_option("--flows", o->flows, "flow sets (seeds) per scenario (default 100: flow sets 0-99, as the stored runs in calibration/)")->check(CLI::Range(1, 100000));
  cmd->add_option("--seed", o->seed, "first seed (flow set k uses seed + k)")->check(seed_validator());
  cmd->add_option("--sample-every", o->sample_every_s, "seconds between the samples of gaps, headways and speeds")->check(CLI::Range(0.1, 60.0));
  cmd->add_flag("--sumo", o->sumo, "also run the same flows in SUMO (netconvert and sumo on PATH)");
  cmd->add_flag("--movements", o->movements,
                "also print each movement's cars and their shares braking at 4.5+ and 8+ m/s^2 (SUMO's beside, where compared): where the hard-braking share comes from");
  cmd->add_option("--sumo-as", o->sumo_as,
                  "how SUMO runs: smarts (default: SMARTS's load parameters; its --default.action-step-length switches SUMO to the "
                  "ballistic update) or plain (SUMO's defaults, the Euler update); --against needs a stored run of the same")
      ->check(CLI::IsMember({"smarts", "plain"}));
  cmd->add_option("--against", o->against, "compare with a stored SUMO run (the folder --sumo -o wrote)");
  cmd->add_option("-o,--out", o->out_dir, "with --sumo: folder for the stored SUMO runs (sumo-SCENARIO.json), for --against");
  cmd->add_option("--sumo-files", o->sumo_files,
                  "with --sumo: keep SUMO's working files (network; routes, fcd-output and log per flow set; the sweeps' per run) in DIR/SCENARIO");
  cmd->add_option("--set", o->sets,
                  "traffic.driver.KEY=VALUE or traffic.vehicle.KEY=VALUE (repeatable): a traffic value for every scenario, its flows "
                  "included, applied after the files (e.g. traffic.driver.idm.time_headway_s=1.0); SUMO's side follows the flows' values; "
                  "world.KEY=VALUE: the simulator's options (as run's), sweeps included")
      ->allow_extra_args(false);  // one KEY=VALUE per --set: what follows is a scenario file
  cmd->add_option("--plots", o->plots_dir,
                  "folder for the distributions as pictures: SCENARIO-{gaps,headways,speeds}.png, interplay's and SUMO's cumulative "
                  "distributions over each other");
  cmd->add_option("--samples", o->samples_dir,
                  "folder for interplay's own statistics and samples (interplay-SCENARIO.json, the layout of a stored SUMO run)");
  cmd->add_option("--trajectories", o->trajectories_dir,
                  "folder for interplay's traffic per flow set, every car every step (SCENARIO-SEED.csv: time_s, vehicle, lane, "
                  "connector, pos_m, speed_mps, accel_mps2), the counterpart of SUMO's fcd-output under --sumo-files");
  c.add(cmd, [o, &out = c.out, &log = c.log] {
    if (o->sumo && !o->against.empty()) throw std::runtime_error("--sumo and --against: choose one");
    if (!o->sumo_files.empty() && !o->sumo) throw std::runtime_error("--sumo-files needs --sumo");
    std::string sumo_bin, netconvert;
    if (o->sumo) {
      sumo_bin = find_on_path("sumo");
      netconvert = find_on_path("netconvert");
      if (sumo_bin.empty() || netconvert.empty())
        throw std::runtime_error("--sumo needs sumo and netconvert on PATH (Debian: apt-get install sumo)");
    }
    const std::vector<std::string> files = o->files.empty() ? paper_scenarios() : o->files;
    if (!o->out_dir.empty()) {
      sim::make_folder(o->out_dir);
      log.open_folder(o->out_dir, "1 thread");
    }
    check_calibrate_sets(o->sets);
    const sim::WorldOptions world_options = world_sets(o->sets);
    nlohmann::json doc;
    doc["flows"] = o->flows;
    doc["seed"] = o->seed;
    doc["set"] = o->sets;
    doc["scenarios"] = nlohmann::json::array();
    std::string text;
    for (const std::string& f : files) {
      auto sc = std::make_shared<const sim::Scenario>(with_traffic_sets(sim::load_scenario(f), o->sets));
      const double duration = sc->ego.start_time_s + sc->simulation.episode_steps * sc->simulation.step_s;
      TrafficStats ours, sumo;
      long collisions = 0;
      // A stored SUMO run that cannot be compared is refused before interplay's side runs.
      std::optional<nlohmann::json> against_doc;
      if (!o->sumo && !o->against.empty()) {
        const fs::path p = fs::path(o->against) / ("sumo-" + sc->name + ".json");
        if (!fs::is_regular_file(p))
          throw std::runtime_error(p.string() + ": no stored SUMO run for " + sc->name + " (write one with calibrate --sumo -o DIR)");
        against_doc = predictor::read_json_file(p);
        const nlohmann::json& stored = *against_doc;
        try {
          // A stored run compares only with the same flow sets: other seeds are other traffic.
          const int stored_flows = stored.at("flows").get<int>();
          const std::uint64_t stored_seed = stored.at("seed").get<std::uint64_t>();
          if (stored_flows != o->flows || stored_seed != o->seed)
            throw std::runtime_error(p.string() + ": SUMO ran flow sets " + std::to_string(stored_seed) + " to " +
                                     std::to_string(stored_seed + static_cast<std::uint64_t>(stored_flows) - 1) + " (\"flows\": " +
                                     std::to_string(stored_flows) + ", \"seed\": " + std::to_string(stored_seed) + "), this run " +
                                     std::to_string(o->seed) + " to " + std::to_string(o->seed + static_cast<std::uint64_t>(o->flows) - 1) +
                                     ": run with --flows " + std::to_string(stored_flows) + " --seed " + std::to_string(stored_seed) +
                                     ", or store SUMO's run of these with --sumo -o DIR");
          if (!stored.contains("sumo_input"))
            throw std::runtime_error(p.string() + ": has no \"sumo_input\" checksum (stored before it was recorded): store SUMO's run "
                                     "again with --sumo -o DIR");
          if (stored.at("sumo_input").get<std::string>() != sumo_input_checksum(sc, o->seed, o->flows, duration))
            throw std::runtime_error(p.string() + ": SUMO ran other input than this run would give it (\"sumo_input\" differs): the "
                                     "scenario file changed, or a --set changes what export-sumo writes (min gap, tau, sigma, accel, "
                                     "decel, speed factor, vehicle size); store SUMO's run of these with --sumo -o DIR");
          // Runs stored before SUMO ran as SMARTS runs it ran it plain.
          const std::string stored_as = stored.value("sumo_as", std::string("plain"));
          if (stored_as != o->sumo_as)
            throw std::runtime_error(p.string() + ": SUMO ran there as \"" + stored_as + "\" (\"sumo_as\"), this run compares against \"" +
                                     o->sumo_as + "\": run with --sumo-as " + stored_as + ", or store SUMO's run with --sumo -o DIR");
        } catch (const nlohmann::json::exception& e) {
          throw std::runtime_error(p.string() + ": not a stored SUMO run: " + predictor::json_error_text(e));
        }
      }
      Progress own(log, "calibrate " + sc->name + ": interplay", static_cast<std::size_t>(o->flows));
      for (int k = 0; k < o->flows; ++k) {
        own.update(static_cast<std::size_t>(k), "flow sets");
        long c = 0;
        const std::uint64_t seed = o->seed + static_cast<std::uint64_t>(k);
        const std::vector<TrafficSample> run = interplay_traffic(sc, seed, duration, world_options, &c);
        if (!o->trajectories_dir.empty()) {
          sim::make_folder(o->trajectories_dir);
          std::string csv = "time_s,vehicle,lane,connector,pos_m,speed_mps,accel_mps2\n";
          char line[256];
          for (const TrafficSample& s : run) {
            std::snprintf(line, sizeof line, "%.2f,%s,%s,%d,%.4f,%.4f,%.4f\n", s.t, s.vehicle.c_str(), s.lane.c_str(), s.connector ? 1 : 0,
                          s.pos_m, s.speed_mps, s.accel_mps2);
            csv += line;
          }
          write_file((fs::path(o->trajectories_dir) / (sc->name + "-" + std::to_string(seed) + ".csv")).string(), csv);
        }
        ours.add(run, sc->simulation.step_s, o->sample_every_s);
        collisions += c;
      }
      own.update(static_cast<std::size_t>(o->flows), "flow sets");
      own.finish();
      nlohmann::json entry{{"scenario", sc->name}, {"duration_s", duration}, {"interplay", ours.summary()}};
      entry["interplay"]["traffic_collisions"] = collisions;
      if (!o->samples_dir.empty()) {
        sim::make_folder(o->samples_dir);
        nlohmann::json mine{{"scenario", sc->name}, {"flows", o->flows}, {"seed", o->seed}, {"summary", entry["interplay"]},
                                  {"gaps_m", thin(ours.gaps_m, 2000)}, {"headways_s", thin(ours.headways_s, 2000)},
                                  {"speeds_mps", thin(ours.speeds_mps, 2000)}, {"emergency_braking", nlohmann::json::array()}};
        for (const TrafficStats::Event& e : ours.emergencies)
          mine["emergency_braking"].push_back({{"flow_set", e.flow_set}, {"seed", o->seed + static_cast<std::uint64_t>(e.flow_set)}, {"vehicle", e.vehicle},
                                                {"t_s", e.t}, {"lane", e.lane}, {"pos_m", e.pos_m}, {"speed_before_mps", e.speed_before_mps},
                                                {"accel_mps2", e.accel_mps2}});
        write_file((fs::path(o->samples_dir) / ("interplay-" + sc->name + ".json")).string(), mine.dump(1) + "\n");
      }
      nlohmann::json sumo_summary;
      nlohmann::json sumo_sweeps = nlohmann::json::array();  // SUMO's side of the scripted sweeps, where it has one
      bool have_sumo = false;
      if (o->sumo) {
        // SUMO's working files (network, routes, fcd-output) live in a temporary folder, or in
        // --sumo-files DIR/SCENARIO to look at; -o keeps only the summaries a later --against reads.
        const bool keep = !o->sumo_files.empty();
        const fs::path dir = keep ? fs::path(o->sumo_files) / sc->name
                                  : fs::temp_directory_path() / ("interplay-calibrate-" + std::to_string(getpid()) + "-" + sc->name);
        sim::make_folder(dir);
        struct Cleanup {
          fs::path p;
          ~Cleanup() {
            std::error_code ec;
            if (!p.empty()) fs::remove_all(p, ec);
          }
        } cleanup{keep ? fs::path() : dir};
        Progress theirs(log, "calibrate " + sc->name + ": SUMO", static_cast<std::size_t>(o->flows));
        for (int k = 0; k < o->flows; ++k) {
          theirs.update(static_cast<std::size_t>(k), "flow sets");
          const std::uint64_t seed = o->seed + static_cast<std::uint64_t>(k);
          const sim::World world(sc, seed);
          const sim::SumoExport x = sim::export_sumo(*sc, world.flows(), sc->name, duration);
          if (k == 0) {
            write_file((dir / (sc->name + ".nod.xml")).string(), x.nodes);
            write_file((dir / (sc->name + ".edg.xml")).string(), x.edges);
            write_file((dir / (sc->name + ".con.xml")).string(), x.connections);
            write_file((dir / (sc->name + ".sumocfg")).string(), x.config);
            if (build_sumo_network(netconvert, dir, sc->name) != 0)
              throw std::runtime_error(f + ": netconvert failed (run export-sumo to see its log)");
          }
          // Kept files are per flow set (seed); in the temporary folder one at a time.
          const std::string tag = keep ? "-" + std::to_string(seed) : "";
          const fs::path routes = dir / (sc->name + tag + ".rou.xml"), fcd = dir / ("fcd" + tag + ".xml");
          write_file(routes.string(), x.routes);
          std::vector<std::string> sumo_args{sumo_bin, "-c", (dir / (sc->name + ".sumocfg")).string(), "-r", routes.string(), "--fcd-output", fcd.string(),
                         "--fcd-output.acceleration", "true", "--seed", std::to_string(seed), "--no-step-log", "true",
                         "--collision.action", "warn"};
          const std::vector<std::string> mode = sumo_mode_options(o->sumo_as, sc->simulation.step_s, true);
          sumo_args.insert(sumo_args.end(), mode.begin(), mode.end());
          if (run_program(sumo_args,
                        dir / ("sumo" + tag + ".log"), sumo_environment()) != 0)
            throw std::runtime_error(f + ": sumo failed on seed " + std::to_string(seed) + " (run export-sumo and sumo to see why)");
          sumo.add(read_fcd(fcd, *sc), sc->simulation.step_s, o->sample_every_s);
        }
        theirs.update(static_cast<std::size_t>(o->flows), "flow sets");
        theirs.finish();
        log.info("[calibrate] " + sc->name + ": SUMO's scripted sweeps");
        sumo_summary = sumo.summary();
        if (const std::optional<nlohmann::json> fe = sumo_forced_entry(sumo_bin, netconvert, dir, *sc, o->sumo_as)) sumo_sweeps.push_back(*fe);
        if (const std::optional<nlohmann::json> fs = sumo_forced_entry_smarts(sumo_bin, dir, *sc, o->sumo_as)) sumo_sweeps.push_back(*fs);
        if (const std::optional<nlohmann::json> ci = sumo_cut_in(sumo_bin, dir, *sc, o->sumo_as)) sumo_sweeps.push_back(*ci);
        have_sumo = true;
        if (!o->out_dir.empty()) {
          nlohmann::json stored{{"scenario", sc->name}, {"flows", o->flows}, {"seed", o->seed}, {"sumo", "Eclipse SUMO 1.15 (Debian 12)"},
                                {"sumo_input", sumo_input_checksum(sc, o->seed, o->flows, duration)}, {"sumo_as", o->sumo_as},
                                {"summary", sumo_summary}, {"gaps_m", thin(sumo.gaps_m, 2000)}, {"headways_s", thin(sumo.headways_s, 2000)},
                                {"speeds_mps", thin(sumo.speeds_mps, 2000)}, {"sweeps", sumo_sweeps}};
          write_file((fs::path(o->out_dir) / ("sumo-" + sc->name + ".json")).string(), stored.dump(1) + "\n");
        }
      } else if (!o->against.empty()) {
        const fs::path p = fs::path(o->against) / ("sumo-" + sc->name + ".json");
        const nlohmann::json& stored = *against_doc;
        try {
          sumo_summary = stored.at("summary");
          sumo.gaps_m = stored.at("gaps_m").get<std::vector<double>>();
          sumo.headways_s = stored.at("headways_s").get<std::vector<double>>();
          sumo.speeds_mps = stored.at("speeds_mps").get<std::vector<double>>();
          // Stored runs from before SUMO ran the sweeps have none.
          if (stored.contains("sweeps")) sumo_sweeps = stored.at("sweeps");
          if (!sumo_sweeps.is_array()) throw std::runtime_error(p.string() + ": \"sweeps\" is not a list");
        } catch (const nlohmann::json::exception& e) {
          throw std::runtime_error(p.string() + ": not a stored SUMO run: " + predictor::json_error_text(e));
        }
        have_sumo = true;
      }
      if (!o->plots_dir.empty()) {
        sim::make_folder(o->plots_dir);
        struct Kind {
          const char* file;
          const char* what;
          const std::vector<double>& ours;
          const std::vector<double>& sumo;
        };
        for (const Kind& k : {Kind{"gaps", "gap, bumper to bumper (m)", ours.gaps_m, sumo.gaps_m},
                              Kind{"headways", "time headway (s)", ours.headways_s, sumo.headways_s},
                              Kind{"speeds", "speed (m/s)", ours.speeds_mps, sumo.speeds_mps}}) {
          const double x_max = std::max(quantile_of(k.ours, 0.98), have_sumo ? quantile_of(k.sumo, 0.98) : 0.0);
          std::vector<Series> lines{ecdf("interplay", thin(k.ours, 2000), x_max, palette(0))};
          if (have_sumo) lines.push_back(ecdf("SUMO 1.15", k.sumo, x_max, palette(1)));
          PlotOptions po;
          po.title = sc->name + ": " + k.file + " (" + std::to_string(o->flows) + " flow sets, to the 98th percentile)";
          po.x_label = k.what;
          po.y_label = "share of samples at or below";
          plot_lines(lines, po, fs::path(o->plots_dir) / (sc->name + "-" + k.file + ".png"));
        }
      }
      std::ostringstream t;
      t.setf(std::ios::fixed);
      t.precision(2);
      const nlohmann::json& s = entry["interplay"];
      t << sc->name << ": " << o->flows << " flow sets x " << duration << " s, no ego; interplay's traffic-vs-traffic collisions "
        << collisions << "\n";
      if (have_sumo) {
        entry["sumo"] = sumo_summary;
        entry["comparison"] = compare(entry["interplay"], sumo_summary, ours, sumo);
        t << "  statistic                                         interplay       SUMO   distance  aim    ok\n";
        for (const auto& r : entry["comparison"]) {
          // A distribution's row has a distance only (KS); its value columns stay empty.
          const auto cell = [](const nlohmann::json& x) {
            char b[32];
            if (x.is_number() && std::isfinite(x.get<double>())) std::snprintf(b, sizeof b, "%10.3f", x.get<double>());
            else std::snprintf(b, sizeof b, "%10s", "-");
            return std::string(b);
          };
          char line[256];
          std::snprintf(line, sizeof line, "  %-48s %s %s %s %5.2f  %s\n", r["statistic"].get<std::string>().c_str(),
                        cell(r["interplay"]).c_str(), cell(r["sumo"]).c_str(), cell(r["distance"]).c_str(), r["aim"].get<double>(),
                        r["within_aim"].get<bool>() ? "yes" : "NO");
          t << line;
        }
      } else {
        t << "  gaps: median " << s["gap_median_m"].get<double>() << " m, p10 " << s["gap_p10_m"].get<double>() << " m, "
          << 100.0 * s["gap_share_below_15m"].get<double>() << " % under 15 m; median headway " << s["headway_median_s"].get<double>()
          << " s\n  speeds p10/p50/p90: " << s["speed_p10_mps"].get<double>() << " / " << s["speed_p50_mps"].get<double>() << " / "
          << s["speed_p90_mps"].get<double>() << " m/s; cars braking at 4.5+ m/s^2: "
          << 100.0 * s["hard_braking_4_5_share"].get<double>() << " %, at 8+: " << 100.0 * s["hard_braking_8_share"].get<double>()
          << " %; junction: " << s["junction_cars"].get<long>() << " cars, mean standing " << s["junction_standing_mean_s"].get<double>()
          << " s\n";
      }
      if (o->movements) {
        // Per movement: which turns and stops the hard-braking share is made of.
        const nlohmann::json none = nlohmann::json::object();
        const nlohmann::json& mine = s.contains("movements") ? s["movements"] : none;
        const nlohmann::json& theirs = have_sumo && sumo_summary.contains("movements") ? sumo_summary["movements"] : none;
        std::set<std::string> names;
        for (const auto& [k, v] : mine.items()) names.insert(k);
        for (const auto& [k, v] : theirs.items()) names.insert(k);
        t << "  movement (first lane>last road lane)              cars  4.5+   8+" << (have_sumo ? "  | SUMO cars  4.5+   8+" : "") << "\n";
        const auto cells = [](const nlohmann::json& m, const std::string& k) {
          char b[64];
          if (!m.contains(k)) return std::string("    -     -    -");
          const double n = m[k]["cars"].get<double>();
          std::snprintf(b, sizeof b, "%5.0f %4.0f%% %3.0f%%", n, 100.0 * m[k]["hard_braking"].get<double>() / n,
                        100.0 * m[k]["emergency_braking"].get<double>() / n);
          return std::string(b);
        };
        for (const std::string& k : names) {
          char line[256];
          std::snprintf(line, sizeof line, "  %-46s %s%s%s\n", k.c_str(), cells(mine, k).c_str(), have_sumo ? "  |    " : "",
                        have_sumo ? cells(theirs, k).c_str() : "");
          t << line;
        }
      }
      // The scripted sweeps: interplay's, and SUMO's where it ran them.
      entry["sweeps"] = nlohmann::json::array();
      const auto num = [](const nlohmann::json& x, const char* unit) {
        if (x.is_null()) return std::string("-");
        char b[48];
        std::snprintf(b, sizeof b, "%.2f%s", x.get<double>(), unit);
        return std::string(b);
      };
      const auto range = [&](const nlohmann::json& x, const char* unit) {
        return x.is_null() ? std::string("none") : num(x[0], "") + " to " + num(x[1], unit);
      };
      for (const std::optional<Sweep>& sw : {forced_entry_sweep(*sc, world_options), cut_in_sweep(*sc, world_options)}) {
        if (!sw) continue;
        nlohmann::json j = sw->summary();
        const auto line = [&](const char* who, const nlohmann::json& x) {
          t << "    " << who << "collisions " << x.at("collisions").get<long>() << " of " << x.at("runs").get<long>() << " (offsets "
            << range(x.at("collision_window"), (" " + sw->offset_unit).c_str()) << "); braking runs " << x.at("braking_runs").get<long>()
            << ", median strongest deceleration " << num(x.at("median_min_accel_mps2"), " m/s^2") << " (strongest "
            << num(x.at("strongest_accel_mps2"), " m/s^2") << "); braking onset " << range(x.at("onset_range_s"), " s")
            << (sw->offset_unit == "s" ? " before arrival" : " after the cut-in began") << "\n";
        };
        t << "  sweep: " << sw->name << " (" << sw->setup << ")\n";
        line(have_sumo ? "interplay: " : "", j);
        for (const nlohmann::json& x : sumo_sweeps)
          if (x.is_object() && x.value("name", "") == sw->name) {
            const bool smarts = x.value("forcing", "") == "smarts-ego";
            try {
              line(smarts ? "SUMO, forcing car a SMARTS ego: " : "SUMO:      ", x);
            } catch (const nlohmann::json::exception& e) {
              throw std::runtime_error(o->against + ": sweep \"" + sw->name + "\" of " + sc->name + ": " + predictor::json_error_text(e));
            }
            j[smarts ? "sumo_smarts_ego" : "sumo"] = x;
          }
        entry["sweeps"].push_back(j);
      }
      text += t.str();
      doc["scenarios"].push_back(entry);
    }
    out.emit(doc, [&] { std::cout << text; });
    return 0;
  });
}

}  // namespace interplay::app
