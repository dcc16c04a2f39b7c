#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <cstdlib>
#include <sstream>
#include <fstream>

#include "interplay/sim/collision.hpp"
#include "interplay/sim/ego_driver.hpp"
#include "interplay/sim/episode.hpp"
#include "interplay/sim/fcd.hpp"
#include "interplay/sim/junction.hpp"
#include "interplay/sim/observation.hpp"
#include "test_util.hpp"

using namespace interplay::sim;
using interplay::test::load;

namespace {

std::shared_ptr<const Scenario> road_scenario(int lanes, double length, const std::string& traffic = "") {
  const std::string yaml = "name: road\nnetwork:\n  roads:\n    - {id: r, start: {x: 0, y: 0}, heading_deg: 0, lanes: " +
                           std::to_string(lanes) + ", segments: [{straight: " + std::to_string(length) +
                           "}]}\n" + traffic + "ego: {start: {x: 5, y: 0}, goal: {x: " + std::to_string(length - 1) +
                           ", y: 0}}\n";
  return std::make_shared<const Scenario>(parse_scenario(yaml, "road.yaml"));
}

IdmDriver idm(double v0) {
  IdmDriver d;
  d.v0_mps = v0;
  return d;
}

// SMARTS's overtake column as an add_vehicle driver: IDM+ with the capped free road, ACC
// coolness, Krauss's release, T = tau = 1 s, capped at 10 m/s, min gap s0.
IdmDriver column_driver(double s0) {
  IdmDriver d = idm(10.0);
  d.plus = true;
  d.free_road = FreeRoad::kCapped;
  d.coolness = 0.99;
  d.krauss_release = true;
  d.T_s = 1.0;
  d.s0_m = s0;
  return d;
}

AgentState agent_of(const World& w, AgentId id) {
  const auto a = w.agent(id);
  REQUIRE(a.has_value());
  return *a;
}

}  // namespace

TEST_CASE("a free car reaches its desired speed; a follower stops about s0 behind a standing car") {
  const auto sc = road_scenario(1, 2000);
  World w(sc, 1);
  const AgentId free = w.add_vehicle(0, {}, 100.0, 0.0, idm(20.0));
  const AgentId standing = w.add_vehicle(0, {}, 1500.0, 0.0, idm(0.001));
  const AgentId follower = w.add_vehicle(0, {}, 1200.0, 15.0, idm(20.0));
  for (int k = 0; k < 600; ++k) w.step();
  CHECK(agent_of(w, free).speed_mps == doctest::Approx(20.0).epsilon(0.005));
  for (int k = 0; k < 600; ++k) w.step();
  const double gap = agent_of(w, standing).s_m - 5.0 - agent_of(w, follower).s_m;
  CHECK(agent_of(w, follower).speed_mps < 0.1);  // creeping at the leader's 1 mm/s
  CHECK(gap > 2.4);
  CHECK(gap < 3.0);
  CHECK(w.counters().traffic_collisions == 0);
}

TEST_CASE("MOBIL in the world: a fast car overtakes a slow one with a continuous lane change") {
  const auto sc = road_scenario(2, 3000);
  World w(sc, 2);
  const AgentId slow = w.add_vehicle(0, {}, 200.0, 10.0, idm(10.0));
  const AgentId fast = w.add_vehicle(0, {}, 120.0, 20.0, idm(25.0));
  double last_d = 0.0, max_step_d = 0.0;
  bool was_left = false;
  for (int k = 0; k < 600; ++k) {
    w.step();
    const AgentState f = agent_of(w, fast);
    const double lateral = f.pose.position.y;  // lane 0 at y = 0, lane 1 at y = 3.2
    max_step_d = std::max(max_step_d, std::abs(lateral - last_d));
    last_d = lateral;
    was_left |= f.lane == 1;
  }
  CHECK(was_left);
  CHECK(agent_of(w, fast).s_m > agent_of(w, slow).s_m + 50.0);
  CHECK(max_step_d < 0.25);  // about 3.2 m over 3 s: no jumps
  CHECK(w.counters().lane_changes >= 1);
  CHECK(w.counters().traffic_collisions == 0);
}

TEST_CASE("flows: even spacing inserts at the rate; random spacing is a Bernoulli trial each step (SUMO's probability)") {
  const auto even = road_scenario(1, 2000, "traffic:\n  flows:\n    - {id: f, from: r/0, to: r/0, rate_vph: 720, spacing: even}\n");
  World w(even, 3);
  for (int k = 0; k < 601; ++k) w.step();  // t = 60.1 s: insertions at 0, 5, ..., 60
  CHECK(w.counters().spawned == 13);
  // 1200 veh/h: p = 1/30 per 0.1 s step; 600 s give 200 +- 14 (one standard deviation), and
  // insertions fall on steps that are not whole seconds too.
  const auto random = road_scenario(1, 2000, "traffic:\n  flows:\n    - {id: f, from: r/0, to: r/0, rate_vph: 1200, spacing: random}\n");
  World r(random, 3);
  long off_second = 0, before = 0;
  for (int k = 0; k < 6000; ++k) {
    r.step();
    if (r.counters().spawned > before && k % 10 != 0) ++off_second;
    before = r.counters().spawned;
  }
  CHECK(r.counters().spawned > 200 - 45);
  CHECK(r.counters().spawned < 200 + 45);
  CHECK(off_second > r.counters().spawned / 2);
  CHECK(r.counters().traffic_collisions == 0);
}

TEST_CASE("krauss_insertion with krauss_release: a queued car enters at s0 below its leader's speed and closes up from below") {
  // A column capped at 10 m/s whose cars are due every 0.5 s: each waits in the queue for the
  // car ahead. SMARTS's overtake column: min gap 3.79 m, tau 1 s; noise-free so the numbers are exact.
  const std::string flow =
      "traffic:\n  flows:\n    - {id: f, from: r/0, to: r/0, rate_vph: 7200, spacing: even, speed_cap_mps: 10.0, lane_changes: false,\n"
      "       driver: {idm: {min_gap_m: 3.79, dawdle_sigma: 0.0, desired_speed_factor: 1.0, time_headway_s: 1.0, krauss_update: euler";
  struct Entry {
    double speed, gap, leader_speed;
  };
  const auto run = [&](bool krauss, std::vector<Entry>* entries, double* min_accel, std::vector<double>* gaps_at_end) {
    const std::string opts = krauss ? ", krauss_release: true, krauss_insertion: true, krauss_safe_speed: false"
                                    : ", krauss_release: false, krauss_insertion: false, krauss_safe_speed: false";
    World w(road_scenario(1, 600, flow + opts + "}}}\n"), 4);
    long seen = 0;
    *min_accel = 0.0;
    for (int k = 0; k < 600; ++k) {
      w.step();
      const std::vector<AgentState> cars = w.agents();
      for (const AgentState& c : cars) *min_accel = std::min(*min_accel, c.accel_mps2);
      if (w.counters().spawned > seen) {
        seen = w.counters().spawned;
        const AgentState& fresh = cars.back();
        const AgentState* ahead = nullptr;  // the nearest car in front
        for (const AgentState& c : cars)
          if (c.id != fresh.id && c.s_m > fresh.s_m && (!ahead || c.s_m < ahead->s_m)) ahead = &c;
        if (ahead) entries->push_back({fresh.speed_mps, ahead->s_m - 5.0 - fresh.s_m, ahead->speed_mps});
      }
    }
    std::vector<AgentState> cars = w.agents();
    std::sort(cars.begin(), cars.end(), [](const AgentState& x, const AgentState& y) { return x.s_m < y.s_m; });
    for (std::size_t i = 0; i + 1 < cars.size(); ++i)
      if (cars[i].s_m > 300.0) gaps_at_end->push_back(cars[i + 1].s_m - 5.0 - cars[i].s_m);
    CHECK(w.counters().traffic_collisions == 0);
  };
  std::vector<Entry> krauss, plain;
  std::vector<double> krauss_gaps, plain_gaps;
  double krauss_min = 0.0, plain_min = 0.0;
  run(true, &krauss, &krauss_min, &krauss_gaps);
  run(false, &plain, &plain_min, &plain_gaps);
  REQUIRE(krauss.size() > 10);
  REQUIRE(plain.size() > 10);
  REQUIRE(!krauss_gaps.empty());
  for (const Entry& e : krauss) {
    CAPTURE(e.gap);
    CHECK(e.gap >= 3.79);
    CHECK(e.gap < 3.79 + 1.1);  // the first step the leader's rear is s0 ahead (it moves up to 1 m a step)
    CHECK(e.speed == doctest::Approx(krauss_safe_follow_speed(e.gap - 3.79, e.leader_speed, 4.5, 4.5, 1.0, 0.1)));
    CHECK(e.speed < e.leader_speed);
  }
  for (const Entry& e : plain) CHECK(e.speed >= e.leader_speed - 1e-9);  // it waited until it could enter at its leader's speed
  CHECK(krauss_min > -0.5);  // closing up from below without braking
  // Downstream the column keeps close to Krauss's s0 + tau v, 13.79 m at 10 m/s (a car closing up
  // behind a leader that still accelerates ends up to 0.6 m wider: 13.79-14.40 m here), closer
  // than without the options (14.16-15.27 m).
  REQUIRE(plain_gaps.size() >= 5);
  double krauss_mean = 0.0, plain_mean = 0.0;
  for (const double g : krauss_gaps) {
    CHECK(g > 13.79 - 0.05);
    CHECK(g < 14.5);
    krauss_mean += g / static_cast<double>(krauss_gaps.size());
  }
  for (const double g : plain_gaps) plain_mean += g / static_cast<double>(plain_gaps.size());
  CHECK(krauss_mean < plain_mean - 0.5);
}

TEST_CASE("krauss_safe_speed: close behind a leader pulling away, a car rides Krauss's safe speed and closes up as slowly") {
  // SMARTS's overtake column: min gap 3.79 m, tau 1 s, cars capped at 10 m/s. The follower starts
  // 4.2 m behind at SUMO's insertion speed (6.63 m/s), noise-free (add_vehicle).
  const double s0 = 3.79, lead_s = 200.0, gap0 = 4.2, dt = 0.1;
  const IdmDriver d = column_driver(s0);
  const double v_in = krauss_safe_follow_speed(gap0 - s0, 10.0, 4.5, 4.5, 1.0, dt);
  struct Run {
    double to_13_6 = -1.0;  // seconds until the gap reaches 13.6 m
    double min_accel = 0.0;
    double worst_krauss = 0.0;  // largest |v - min(v_prev + a dt, safe speed)|
    double end_gap = 0.0;
  };
  const auto run = [&](bool safe_speed) {
    const std::string drv = std::string("traffic:\n  flows: []\n  driver: {idm: {krauss_update: euler, dawdle_on_bounds: false, krauss_safe_speed: ") +
                            (safe_speed ? "true" : "false") + "}}\n";
    World w(road_scenario(1, 600, drv), 5);
    const AgentId lead = w.add_vehicle(0, {}, lead_s, 10.0, d);
    const AgentId car = w.add_vehicle(0, {}, lead_s - 5.0 - gap0, v_in, d);
    Run r;
    for (int k = 0; k < 200; ++k) {
      const AgentState l0 = agent_of(w, lead), c0 = agent_of(w, car);
      const double safe = krauss_safe_follow_speed(l0.s_m - 5.0 - c0.s_m - s0, l0.speed_mps, 4.5, 4.5, 1.0, dt);
      w.step();
      const AgentState l = agent_of(w, lead), c = agent_of(w, car);
      r.min_accel = std::min(r.min_accel, c.accel_mps2);
      r.worst_krauss = std::max(r.worst_krauss, std::abs(c.speed_mps - std::min(c0.speed_mps + 2.6 * dt, safe)));
      r.end_gap = l.s_m - 5.0 - c.s_m;
      if (r.to_13_6 < 0 && r.end_gap >= 13.6) r.to_13_6 = (k + 1) * dt;
    }
    CHECK(w.counters().traffic_collisions == 0);
    return r;
  };
  const Run krauss = run(true), plain = run(false);
  // With the option every step is Krauss's v' = min(v + a dt, safe speed), no braking, and the gap
  // relaxes to s0 + tau v with Krauss's time constant v / b + tau: 13.6 m after 11.8 s.
  CHECK(krauss.worst_krauss < 1e-9);
  CHECK(krauss.min_accel > -1e-9);
  CHECK(krauss.to_13_6 > 10.0);
  CHECK(krauss.end_gap == doctest::Approx(13.79).epsilon(0.005));
  // IDM's command alone lags the rising safe speed (by up to 0.23 m/s), falls back and gets there
  // 3.5 s earlier (8.3 s).
  CHECK(plain.worst_krauss > 0.1);
  CHECK(plain.to_13_6 > 0.0);
  CHECK(plain.to_13_6 < krauss.to_13_6 - 2.0);
}

TEST_CASE("krauss_safe_speed with driver noise: a column dawdles on its safe speed as Krauss's does, without the noise piling up") {
  // The overtake's column with SMARTS's sigma 0.5: every car at its cap or on its safe speed.
  // Krauss's car regains its safe speed the step after it dawdled, so the column keeps about
  // minGap + tau v (SUMO: median 13.9 m); IDM's interaction term would regain it only gently.
  const std::string flow =
      "traffic:\n  flows:\n    - {id: f, from: r/0, to: r/0, rate_vph: 7200, spacing: even, speed_cap_mps: 10.0, lane_changes: false,\n"
      "       driver: {idm: {min_gap_m: 3.79, dawdle_sigma: 0.5, desired_speed_factor: 1.0, time_headway_s: 1.0,"
      " krauss_release: true, krauss_insertion: true, krauss_safe_speed: true, krauss_update: euler, dawdle_on_bounds: false}}}\n";
  World w(road_scenario(1, 1200, flow), 6);
  std::vector<double> gaps;
  for (int k = 0; k < 1200; ++k) {
    w.step();
    if (k % 10 != 0 || k < 300) continue;
    std::vector<AgentState> cars = w.agents();
    std::sort(cars.begin(), cars.end(), [](const AgentState& x, const AgentState& y) { return x.s_m < y.s_m; });
    for (std::size_t i = 0; i + 1 < cars.size(); ++i)
      if (cars[i].s_m > 400.0) gaps.push_back(cars[i + 1].s_m - 5.0 - cars[i].s_m);
  }
  REQUIRE(gaps.size() > 100);
  std::sort(gaps.begin(), gaps.end());
  const double median = gaps[gaps.size() / 2];
  // 13.90 m (p10 13.84, p90 14.01). Riding the safe speed without dawdling, cars sit on minGap + tau v
  // behind dawdling leaders (the overtake's median 13.74 m); the noise piling up on IDM's term
  // would hold them ~15 % beyond it (~15.9 m).
  CHECK(median > 13.85);
  CHECK(median < 14.1);
  CHECK(gaps[gaps.size() / 10] > 13.79 - 0.1);
  CHECK(gaps[gaps.size() * 9 / 10] < 14.5);
  CHECK(w.counters().traffic_collisions == 0);
}

TEST_CASE("flow selection: every subset of 1-4 of the 14 intersection routes equally likely") {
  const auto sc = std::make_shared<const Scenario>(load("intersection"));
  std::map<std::size_t, int> sizes;
  const int n = 3000;
  for (int seed = 0; seed < n; ++seed) {
    World w(sc, static_cast<std::uint64_t>(seed));
    sizes[w.flows().size()]++;
    for (const FlowRealisation& f : w.flows()) {
      CHECK(f.rate_vph >= 300.0);
      CHECK(f.rate_vph <= 600.0);
      CHECK(f.begin_s <= 3.0);
    }
  }
  // P(k) = C(14, k) / 1470: 14, 91, 364, 1001.
  CHECK(sizes.size() == 4);
  CHECK(sizes[4] / double(n) == doctest::Approx(1001.0 / 1470).epsilon(0.05));
  CHECK(sizes[3] / double(n) == doctest::Approx(364.0 / 1470).epsilon(0.12));
  CHECK(sizes[1] + sizes[2] > 0);
  // Merge: 2 or 3 of its 3 lanes, the full set with probability 1/4.
  const auto mg = std::make_shared<const Scenario>(load("merge"));
  int three = 0;
  for (int seed = 0; seed < 2000; ++seed) three += World(mg, static_cast<std::uint64_t>(seed)).flows().size() == 3;
  CHECK(three / 2000.0 == doctest::Approx(0.25).epsilon(0.15));
}

TEST_CASE("episodes: every scenario runs to completion with zero traffic-vs-traffic collisions") {
  // The full 1000 episodes per scenario is `interplay run SCENARIO --episodes 1000` (closing note).
  for (const char* name : {"intersection", "merge", "overtake"}) {
    const auto sc = std::make_shared<const Scenario>(load(name));
    long collisions = 0;
    std::map<EpisodeEvent, int> outcomes;
    for (std::uint64_t seed = 0; seed < 60; ++seed) {
      Episode ep(sc);
      ep.reset(seed);
      long guard = 0;
      while (!ep.done() && guard++ < 2000) ep.step(rule_based_plan(ep.world()));
      CHECK(ep.done());
      CHECK(ep.log().outcome != EpisodeEvent::kNone);
      CHECK(ep.log().ego_steps <= sc->simulation.episode_steps);
      collisions += ep.log().traffic_collisions;
      outcomes[ep.log().outcome]++;
    }
    CAPTURE(name);
    CHECK(collisions == 0);
    CHECK(outcomes[EpisodeEvent::kReachedGoal] > 0);
  }
}

namespace {

// A short episode's fingerprint: the hash of its log's first 10, 20, ... frames (world steps
// from the start of the warm-up), the rule-based ego driving. Fixed length, so a change shows as
// the first checkpoint that differs.
std::vector<std::uint64_t> fingerprint(const std::shared_ptr<const Scenario>& sc, std::uint64_t seed, std::size_t frames) {
  Episode ep(sc);
  ep.reset(seed);
  while (!ep.done() && ep.log().frames.size() < frames) ep.step(rule_based_plan(ep.world()));
  std::vector<std::uint64_t> out;
  EpisodeLog prefix = ep.log();
  for (std::size_t k = 10; k <= frames && k <= ep.log().frames.size(); k += 10) {
    prefix.frames.assign(ep.log().frames.begin(), ep.log().frames.begin() + static_cast<long>(k));
    out.push_back(hash_log(prefix));
  }
  return out;
}

}  // namespace

TEST_CASE("determinism: the same seed gives a bit-identical episode (golden fingerprints, tests/sim/golden.txt)") {
  // tests/sim/golden.txt: "scenario seed frames h10 h20 ...", for this toolchain (Debian 12,
  // g++ 12, x86-64). A change means the simulation's behaviour changed: say why in the commit and
  // refresh the file with scripts/update-golden (INTERPLAY_UPDATE_GOLDEN=FILE writes it).
  const std::string file = std::string(INTERPLAY_SOURCE_DIR) + "/tests/sim/golden.txt";
  const char* update = std::getenv("INTERPLAY_UPDATE_GOLDEN");
  std::ostringstream fresh;
  std::ifstream in(file);
  REQUIRE_MESSAGE((in || update), file << " is missing: run scripts/update-golden");
  std::map<std::string, std::vector<std::uint64_t>> golden;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream l(line);
    std::string name;
    std::uint64_t seed = 0, frames = 0, h = 0;
    l >> name >> seed >> frames;
    auto& v = golden[name + " " + std::to_string(seed)];
    while (l >> h) v.push_back(h);
  }
  fresh << "# scenario seed frames, then the log hash after every 10 frames (scripts/update-golden)\n";
  constexpr std::size_t kFrames = 300;  // 30 s: warm-up and the ego's first seconds
  for (const char* name : {"intersection", "merge", "overtake"}) {
    const auto sc = std::make_shared<const Scenario>(load(name));
    for (std::uint64_t seed : {0, 3, 7, 11}) {
      const auto fp = fingerprint(sc, seed, kFrames);
      CHECK(fp == fingerprint(sc, seed, kFrames));  // the same run twice
      fresh << name << " " << seed << " " << kFrames;
      for (std::uint64_t h : fp) fresh << " " << h;
      fresh << "\n";
      if (update) continue;
      const auto it = golden.find(std::string(name) + " " + std::to_string(seed));
      if (it == golden.end()) {
        FAIL_CHECK(std::string(name) << " seed " << seed << ": not in " << file << " (run scripts/update-golden)");
        continue;
      }
      std::size_t same = 0;
      while (same < fp.size() && same < it->second.size() && fp[same] == it->second[same]) ++same;
      if (same < fp.size() || fp.size() != it->second.size())
        FAIL_CHECK(std::string(name) << " seed " << seed << ": identical for the first " << 10 * same << " frames, different by frame "
                        << 10 * (same + 1) << " (" << 0.1 * static_cast<double>(10 * (same + 1))
                        << " s): the simulation's behaviour changed there");
    }
  }
  if (update) {
    std::ofstream(update) << fresh.str();
    MESSAGE("wrote " << update);
  }
}

TEST_CASE("the ego takes over a traffic car sitting in the first 5-10 m of its start lane") {
  const auto sc = std::make_shared<const Scenario>(load("overtake"));
  int taken = 0;
  for (std::uint64_t seed = 0; seed < 40; ++seed) {
    Episode ep(sc);
    ep.reset(seed);
    const EgoState e = ep.world().ego_state();
    if (e.speed_mps < 10.5) {
      ++taken;
      CHECK(e.pose.position.y == doctest::Approx(96.8).epsilon(1e-3));
    }
    // Never an instant collision at appearance.
    CHECK(ep.world().ego_contacts().empty());
  }
  CHECK(taken > 0);
}

TEST_CASE("observation: the paper's shapes, ego frame, nearest neighbours first, exact-zero padding") {
  const auto sc = std::make_shared<const Scenario>(load("merge"));
  Episode ep(sc);
  ep.reset(3);
  for (int k = 0; k < 20; ++k) ep.step(rule_based_plan(ep.world()));
  const std::size_t f = ep.log().frames.size() - 1;
  Observation obs = observe(ep.log(), f, *sc);
  CHECK(obs.ego_state.size() == 11 * 5);
  CHECK(obs.neighbors_state.size() == 5 * 11 * 5);
  CHECK(obs.ego_map.size() == 3 * 51 * 4);
  CHECK(obs.neighbors_map.size() == 5 * 3 * 51 * 4);
  // The ego's current state: at the origin heading +x, x nudged off exact zero.
  CHECK(obs.ego(10, 0) == Observation::kNudge);
  CHECK(obs.ego(10, 1) == 0.0f);
  CHECK(obs.ego(10, 2) == 0.0f);
  CHECK(obs.ego(10, 3) > 5.0f);
  // Past states lie behind the ego.
  CHECK(obs.ego(0, 0) < -5.0f);
  // Neighbours ordered by distance; empty slots all zero.
  double last = -1.0;
  for (int i = 0; i < Observation::kNeighbors; ++i) {
    if (obs.neighbor_ids[static_cast<std::size_t>(i)] < 0) {
      for (int t = 0; t < 11; ++t)
        for (int c = 0; c < 5; ++c) CHECK(obs.neighbor(i, t, c) == 0.0f);
      continue;
    }
    const float x = obs.neighbor(i, 10, 0), y = obs.neighbor(i, 10, 1);
    CHECK(x != 0.0f);
    const double d = std::hypot(x, y);
    CHECK(d >= last - 1e-3);
    last = d;
  }
  // Map padding: a waypoint is padding exactly when its speed limit is 0, and then all zero.
  for (std::size_t k = 0; k < obs.neighbors_map.size(); k += 4)
    if (obs.neighbors_map[k + 3] == 0.0f) {
      CHECK(obs.neighbors_map[k] == 0.0f);
      CHECK(obs.neighbors_map[k + 1] == 0.0f);
    }
  CHECK(obs.ego_map[3] > 0.0f);  // lane 0, waypoint 0 is real
  CHECK_FALSE(obs.reference_paths.empty());
}

TEST_CASE("collision boxes: Box2D's 1 cm skin is compensated") {
  const OrientedBox a{{{0.0, 0.0}, 0.0}, 4.0, 2.0};
  OrientedBox b = a;
  b.pose.position.x = 4.005;  // 5 mm apart
  CHECK_FALSE(boxes_overlap(a, b));
  b.pose.position.x = 3.995;  // 5 mm overlap
  CHECK(boxes_overlap(a, b));
  b.pose.position = {0.0, 2.005};
  CHECK_FALSE(boxes_overlap(a, b));
  b.pose.position = {0.0, 1.995};
  CHECK(boxes_overlap(a, b));
  // Far from the origin (a 20 km road) the test keeps its precision.
  OrientedBox c{{{20000.0, 50.0}, 0.3}, 4.0, 2.0}, e = c;
  e.pose.position = c.pose.position + unit_from_heading(0.3) * 4.01;
  CHECK_FALSE(boxes_overlap(c, e));
  e.pose.position = c.pose.position + unit_from_heading(0.3) * 3.99;
  CHECK(boxes_overlap(c, e));
  // The broad phase finds exactly the narrow-phase pairs.
  CollisionIndex index;
  index.update(0, a);
  index.update(1, OrientedBox{{{3.9, 0.5}, 0.2}, 4.0, 2.0});
  index.update(2, OrientedBox{{{30.0, 0.0}, 0.0}, 4.0, 2.0});
  index.update(3, OrientedBox{{{33.0, 1.0}, 1.0}, 4.0, 2.0});
  const auto pairs = index.all_pairs();
  REQUIRE(pairs.size() == 2);
  CHECK(pairs[0] == std::pair<std::int32_t, std::int32_t>{0, 1});
  CHECK(pairs[1] == std::pair<std::int32_t, std::int32_t>{2, 3});
}

TEST_CASE("ego execution: target pose caps the move at 2.8 m; the bicycle tracks a plan within its limits") {
  EgoState ego{{{0.0, 0.0}, 0.0}, 10.0, 0.0, 0.0, 0.0};
  Trajectory far;
  far.points.push_back({5.0, 0.0, 0.1, 30.0, 0.0});
  EgoExecutionParams p;
  p.mode = EgoExecutionParams::Mode::kTargetPose;
  EgoState next = execute_plan(ego, far, p, 0.1);
  CHECK(next.pose.position.x == doctest::Approx(2.8));
  CHECK(next.pose.heading_rad == doctest::Approx(0.1));
  // Bicycle on an arc of radius 30 m at 10 m/s: the path is followed within 0.3 m.
  p.mode = EgoExecutionParams::Mode::kBicycle;
  const double R = 30.0, v = 10.0;
  auto arc_point = [&](double s) {
    return TrajectoryPoint{R * std::sin(s / R), R * (1 - std::cos(s / R)), s / R, v, 0.0};
  };
  double worst = 0.0, travelled = 0.0;
  for (int k = 0; k < 40; ++k) {
    Trajectory plan;
    const double s0 = travelled;
    for (int i = 1; i <= 30; ++i) plan.points.push_back(arc_point(s0 + v * 0.1 * i));
    const EgoState before = ego;
    ego = execute_plan(ego, plan, p, 0.1);
    travelled += 0.5 * (before.speed_mps + ego.speed_mps) * 0.1;
    worst = std::max(worst, std::abs(distance(ego.pose.position, Vec2{0.0, R}) - R));
    CHECK(std::abs(ego.steer_rad) <= p.max_steer_rad + 1e-12);
    CHECK(std::abs(ego.steer_rad - before.steer_rad) <= p.max_steer_rate_rps * 0.1 + 1e-12);
  }
  CHECK(worst < 0.3);
  CHECK(ego.speed_mps == doctest::Approx(10.0).epsilon(0.01));
  // An empty plan brakes.
  const EgoState stop = execute_plan(ego, Trajectory{}, p, 0.1);
  CHECK(stop.speed_mps < ego.speed_mps);
}

TEST_CASE("fcd CSV: one row per vehicle and step, values as logged, parseable back") {
  const auto sc = std::make_shared<const Scenario>(load("merge"));
  Episode ep(sc);
  ep.reset(4);
  while (!ep.done()) ep.step(rule_based_plan(ep.world()));
  std::string csv = fcd_csv_header();
  append_fcd_csv(ep.log(), *sc, csv);
  std::size_t expected_rows = 0;
  for (const EpisodeFrame& f : ep.log().frames) expected_rows += f.agents.size();
  std::vector<std::string> lines;
  for (std::size_t a = 0, b; a < csv.size(); a = b + 1) {
    b = csv.find('\n', a);
    REQUIRE(b != std::string::npos);  // every row ends with a newline
    lines.push_back(csv.substr(a, b - a));
  }
  REQUIRE(lines.size() == expected_rows + 1);
  CHECK(lines[0] == "seed,step,time_s,id,ego,flow,lane,s_m,d_m,x_m,y_m,heading_rad,speed_mps,accel_mps2,length_m,width_m");
  // The ego's row in its last frame, field by field.
  const EpisodeFrame& last = ep.log().frames.back();
  const auto ego = std::find_if(last.agents.begin(), last.agents.end(), [](const AgentState& a) { return a.is_ego; });
  REQUIRE(ego != last.agents.end());
  const std::size_t row = expected_rows - last.agents.size() + static_cast<std::size_t>(ego - last.agents.begin()) + 1;
  std::vector<std::string> f;
  for (std::size_t a = 0, b = 0; b != std::string::npos; a = b + 1) {
    b = lines[row].find(',', a);
    f.push_back(lines[row].substr(a, b == std::string::npos ? std::string::npos : b - a));
  }
  REQUIRE(f.size() == 16);
  CHECK(f[0] == "4");
  CHECK(std::stol(f[1]) == last.step);
  CHECK(f[4] == "1");
  CHECK(f[5] == "-1");
  CHECK(f[6] == (ego->lane != kNoLane ? sc->graph.lane(ego->lane).name : std::string()));
  CHECK(std::stod(f[9]) == doctest::Approx(ego->pose.position.x).epsilon(1e-6));
  CHECK(std::stod(f[10]) == doctest::Approx(ego->pose.position.y).epsilon(1e-6));
  CHECK(std::stod(f[12]) == doctest::Approx(ego->speed_mps).epsilon(1e-4));
}

TEST_CASE("ego entry as SMARTS's: take over a car in the window, wait while one overlaps the start, else enter at the start speed") {
  const auto sc = std::make_shared<const Scenario>(load("overtake"));  // start 10 m into road/0, 13.89 m/s
  const LaneId lane = sc->ego.start_lane;
  const IdmDriver idm;
  {  // A car whose centre is 12 m in (not in the 5-10 m window) overlaps the start: blocked.
    World w(sc, 1);
    w.add_vehicle(lane, {}, 14.5, 0.0, idm);
    CHECK(w.start_blocked());
  }
  {  // A car centred 8 m in is in the window: taken over, with its speed.
    World w(sc, 1);
    w.add_vehicle(lane, {}, 10.5, 4.0, idm);
    CHECK_FALSE(w.start_blocked());
    const AgentState e = w.spawn_ego();
    CHECK(e.speed_mps == doctest::Approx(4.0));
    CHECK(w.vehicle_count() == 0);
  }
  {  // A slow car 20 m ahead: the ego still enters at the start speed (SMARTS checks nothing ahead).
    World w(sc, 1);
    w.add_vehicle(lane, {}, 32.5, 2.0, idm);
    CHECK_FALSE(w.start_blocked());
    const AgentState e = w.spawn_ego();
    CHECK(e.speed_mps == doctest::Approx(13.89));
    CHECK(w.vehicle_count() == 1);
  }
}

namespace {

// The intersection without flows, its traffic drivers' junction values set by `junction`.
std::shared_ptr<const Scenario> quiet_intersection(const std::function<void(JunctionParams&)>& junction) {
  Scenario sc = load("intersection");
  sc.traffic.flows.clear();
  sc.traffic.selection.min_flows = 0;
  sc.traffic.selection.max_flows = 0;
  junction(sc.traffic.driver.junction);
  return std::make_shared<const Scenario>(std::move(sc));
}

// ... with `visibility` (SUMO's foe visibility on minor links).
std::shared_ptr<const Scenario> cautious_intersection(double visibility) {
  return quiet_intersection([&](JunctionParams& j) { j.foe_visibility_m = visibility; });
}

IdmDriver krauss_braking(double v0) {
  IdmDriver d = idm(v0);
  d.plus = true;
  d.free_road = FreeRoad::kCapped;
  d.brake_onset = 1.0;
  d.late_braking = true;
  return d;
}

}  // namespace

TEST_CASE("wait_in_box (SUMO's internal junction): a major-road left turner waits inside the box, not at its line") {
  for (const bool in_box : {false, true}) {
    CAPTURE(in_box);
    const auto sc = quiet_intersection([&](JunctionParams& j) { j.wait_in_box = in_box; });
    const auto& g = sc->graph;
    const LaneId from = *g.find_lane("from_west/1"), to = *g.find_lane("to_north/0");
    const LaneId conn = *g.find_lane("centre:from_west/1>to_north/0");
    const LaneId oncoming = *g.find_lane("from_east/1"), oncoming_to = *g.find_lane("to_west/1");
    // The left turn gives way to the oncoming inner lane from 5.0 m in (and has priority over the
    // minor roads before that): its waiting point is 4.0 m in, where SUMO's is 3.71 m.
    World w(sc, 3);
    // The oncoming car (10 m/s) reaches the shared zone 4.5 s from now and leaves it at 5.5 s; the
    // left turner is at its line after about 2.5 s and would need until past 5 s to clear the zone
    // from there: it must let it pass.
    const AgentId turner = w.add_vehicle(from, g.shortest_route(from, to), g.lane(from).length_m() - 20.0, 8.0, krauss_braking(13.89));
    const AgentId straight = w.add_vehicle(oncoming, g.shortest_route(oncoming, oncoming_to), g.lane(oncoming).length_m() - 40.0, 10.0,
                                           krauss_braking(10.0));
    bool stood = false, reached = false;
    LaneId stood_lane = kNoLane;
    double stood_s = 0.0, strongest = 0.0, last_speed = 8.0;
    for (int k = 0; k < 150; ++k) {
      w.step();
      const auto a = w.agent(turner);
      if (!a) break;
      strongest = std::min(strongest, (a->speed_mps - last_speed) / 0.1);
      last_speed = a->speed_mps;
      if (!stood && a->speed_mps < 0.05) {
        stood = true;
        stood_lane = a->lane;
        stood_s = a->s_m;
        CHECK(w.agent(straight).has_value());  // it stands while the oncoming car is still there
      }
      reached |= a->lane == to;
    }
    REQUIRE(stood);
    if (in_box) {
      CHECK(stood_lane == conn);
      CHECK(stood_s == doctest::Approx(4.0).epsilon(0.03));
    } else {
      CHECK(stood_lane == from);
      CHECK(stood_s == doctest::Approx(g.lane(from).length_m() - 0.5).epsilon(0.001));
    }
    CHECK(strongest > -4.6);  // the stop inside was planned from the approach on, at b at most
    CHECK(reached);  // and went once it had passed
    CHECK(w.counters().traffic_collisions == 0);
  }
}

TEST_CASE("wait_in_box: a car already in the junction goes first through a zone the waiting point lies in") {
  // The major-road left turn from the east waits 4.0 m in, inside the zone it shares with the
  // minor road's left turn from the north (3.4-7.6 m on it). A minor car already in the box
  // crossing that zone goes first: the major car stops before the zone, not at its waiting point
  // (it had claimed the zone by first come and then stood in it, and the minor car stood in the
  // box behind it: 2 collisions from behind in 1000 flow sets).
  const auto sc = quiet_intersection([](JunctionParams& j) { j.wait_in_box = true; });
  const auto& g = sc->graph;
  const LaneId minor_conn = *g.find_lane("centre:from_north/0>to_east/1"), minor_to = *g.find_lane("to_east/1");
  const LaneId major = *g.find_lane("from_east/1"), major_to = *g.find_lane("to_south/0");
  const LaneId major_conn = *g.find_lane("centre:from_east/1>to_south/0");
  World w(sc, 3);
  const AgentId minor = w.add_vehicle(minor_conn, g.shortest_route(minor_conn, minor_to), 1.0, 2.7, krauss_braking(13.89));
  const AgentId turner = w.add_vehicle(major, g.shortest_route(major, major_to), g.lane(major).length_m() - 2.0, 6.3, krauss_braking(13.89));
  double furthest_while_minor_in_zone = -1.0, minor_slowest = 99.0;
  for (int k = 0; k < 100; ++k) {
    w.step();
    const auto m = w.agent(minor);
    const auto t = w.agent(turner);
    if (!t) break;  // gone: through the junction
    if (m && m->lane == minor_conn) {
      minor_slowest = std::min(minor_slowest, m->speed_mps);
      if (m->s_m < 13.6 + 5.0 && t->lane == major_conn) furthest_while_minor_in_zone = std::max(furthest_while_minor_in_zone, t->s_m);
    }
  }
  CHECK(furthest_while_minor_in_zone < 3.4);  // it held before the shared zone
  CHECK(minor_slowest > 1.0);                  // the minor car was not stopped in the box
  CHECK(w.counters().traffic_collisions == 0);
}

TEST_CASE("adjacent_approach_only: through traffic on the neighbouring lane counts while it approaches, not once in the box") {
  // The minor road's right turn into to_east/0 yields to the through traffic of both lanes of the
  // major road (SUMO's junction logic too: link 7 answers to links 11 and 12). A through car on
  // the lane beside its target (from_west/1 > to_east/1) already in the box no longer holds it
  // with the option (a slow one, that would hold it until it cleared the zone); one still
  // approaching does, either way.
  for (const bool approach_only : {false, true})
    for (const bool foe_in_box : {true, false}) {
      CAPTURE(approach_only);
      CAPTURE(foe_in_box);
      const auto sc = quiet_intersection([&](JunctionParams& j) { j.adjacent_approach_only = approach_only; });
      const auto& g = sc->graph;
      const LaneId minor = *g.find_lane("from_south/0"), minor_to = *g.find_lane("to_east/0");
      const LaneId foe_conn = *g.find_lane("centre:from_west/1>to_east/1"), foe_lane = *g.find_lane("from_west/1");
      const LaneId foe_to = *g.find_lane("to_east/1");
      World w(sc, 3);
      if (foe_in_box)
        w.add_vehicle(foe_conn, g.shortest_route(foe_conn, foe_to), 1.0, 4.0, krauss_braking(13.89));  // slow: 4.6 s to clear
      else
        w.add_vehicle(foe_lane, g.shortest_route(foe_lane, foe_to), g.lane(foe_lane).length_m() - 20.0, 13.89, krauss_braking(13.89));
      w.step();  // the occupancy index holds the foe when the minor car first decides
      const AgentId car = w.add_vehicle(minor, g.shortest_route(minor, minor_to), g.lane(minor).length_m() - 0.5, 0.0, krauss_braking(13.89));
      for (int k = 0; k < 3; ++k) w.step();
      const double v = agent_of(w, car).speed_mps;
      if (approach_only && foe_in_box)
        CHECK(v > 0.3);  // it goes beside the car in the box
      else
        CHECK(v < 0.05);  // it waits for it
      for (int k = 0; k < 100; ++k) w.step();
      CHECK(w.counters().traffic_collisions == 0);
    }
}

TEST_CASE("cautious approach (SUMO's minor-link visibility): slow to the speed that can still stop once it sees, then go") {
  for (const UpdateScheme update : {UpdateScheme::kEuler, UpdateScheme::kBallistic})
  for (const double visibility : {0.0, 4.5}) {
    CAPTURE(visibility);
    CAPTURE(static_cast<int>(update));
    Scenario base = *cautious_intersection(visibility);
    base.traffic.driver.idm.krauss_update = update;
    const auto sc = std::make_shared<const Scenario>(std::move(base));
    const LaneId from = *sc->graph.find_lane("from_south/0"), to = *sc->graph.find_lane("to_north/0");
    const double line = sc->graph.lane(from).length_m();
    World w(sc, 3);
    const AgentId car = w.add_vehicle(from, sc->graph.shortest_route(from, to), 5.0, 13.0, krauss_braking(13.89));
    double speed_at_visibility = -1.0, strongest = 0.0, last_speed = 13.0, max_on_connector = 0.0;
    for (int k = 0; k < 150; ++k) {
      w.step();
      const auto a = w.agent(car);
      if (!a) break;
      strongest = std::min(strongest, (a->speed_mps - last_speed) / 0.1);
      last_speed = a->speed_mps;
      if (a->lane == from && speed_at_visibility < 0.0 && line - a->s_m <= 4.5 + 0.5) speed_at_visibility = a->speed_mps;
      if (a->lane != from) max_on_connector = std::max(max_on_connector, a->speed_mps);
    }
    REQUIRE(speed_at_visibility >= 0.0);
    if (visibility > 0.0) {
      // SUMO's safe stop speed over the 4.5 m with headway 0: 6.59 m/s on its Euler staircase at
      // b 4.5; with the ballistic update the speed v that can stop within 4.5 m after one more
      // step at v, -b dt + sqrt((b dt)^2 + 2 b g) = 5.93 m/s. The car is down to it at the
      // visibility point, then accelerates.
      const double v_see = update == UpdateScheme::kEuler ? 6.59 : 5.93;
      CHECK(speed_at_visibility <= v_see + 0.3);
      CHECK(speed_at_visibility > v_see - 0.6);
      CHECK(strongest < -4.4);  // it braked as late as it could, at b
      CHECK(strongest > -5.0);
    } else {
      CHECK(speed_at_visibility > 12.0);  // no foe and nothing to see: straight on at speed
    }
    CHECK(max_on_connector > 7.0);  // nothing came: it went on
    CHECK(w.counters().traffic_collisions == 0);
  }
}

TEST_CASE("the SUMO world's mapping: external cars land on the lane, s and d of their front; ids persist; connectors by continuity") {
  const auto sc = std::make_shared<const Scenario>(load("intersection"));
  const LaneGraph& g = sc->graph;
  World w(sc, 0);
  const LaneId approach = *g.find_lane("from_south/0");
  const LaneId major = *g.find_lane("from_west/1");
  const auto at = [&](const std::string& id, LaneId lane, double s, double d, const std::string& sumo_lane) {
    const Pose2 p = g.pose_at(lane, s, d);
    ExternalVehicle x;
    x.id = id;
    x.front = p.position;
    x.heading_rad = p.heading_rad;
    x.speed_mps = 7.5;
    x.accel_mps2 = -0.5;
    x.length_m = 5.0;
    x.width_m = 1.8;
    x.lane = sumo_lane;
    return x;
  };
  // SUMO's lane ids name ours (EDGE_INDEX for ROAD/INDEX); the front's projection gives s and d.
  w.step_external({at("south.0", approach, 20.0, 0.3, "from_south_0"), at("west.0", major, 35.0, 0.0, "from_west_1"),
                   at("ego", major, 60.0, 0.0, "from_west_1")},
                  "ego");
  CHECK(w.time_s() == doctest::Approx(sc->simulation.step_s));
  auto cars = w.agents();
  REQUIRE(cars.size() == 2);  // "ego" is the ego's entry in SUMO, not traffic
  // New cars are numbered in the order of their SUMO ids.
  CHECK(cars[0].lane == approach);
  CHECK(cars[0].s_m == doctest::Approx(20.0).epsilon(1e-6));
  CHECK(cars[0].d_m == doctest::Approx(0.3).epsilon(1e-6));
  CHECK(cars[0].speed_mps == 7.5);
  CHECK(cars[0].accel_mps2 == -0.5);
  CHECK(cars[0].length_m == 5.0);
  // The body's centre is half a length behind the front, along the heading.
  const Pose2 front = g.pose_at(approach, 20.0, 0.3);
  CHECK(distance(cars[0].pose.position, front.position) == doctest::Approx(2.5).epsilon(1e-9));
  CHECK(cars[0].collision_length_m == sc->traffic.vehicle.collision_length_m);
  CHECK(cars[1].lane == major);
  CHECK(cars[1].s_m == doctest::Approx(35.0).epsilon(1e-6));
  const AgentId south = cars[0].id, west = cars[1].id;
  CHECK(south < west);
  CHECK(w.counters().spawned == 2);

  // Inside the junction SUMO names an internal lane; several connectors overlap there, so the
  // car's last lane decides: a successor of from_south/0 wins over any other connector.
  const Lane& a = g.lane(approach);
  REQUIRE(!a.successors.empty());
  for (const LaneId c : a.successors) {
    World v(sc, 0);
    v.step_external({at("south.0", approach, a.length_m() - 0.5, 0.0, "from_south_0")}, "");
    const double s = 0.6 * g.lane(c).length_m();
    v.step_external({at("south.0", c, s, 0.0, ":centre_0_0")}, "");
    const auto one = v.agents();
    REQUIRE(one.size() == 1);
    CHECK(one[0].lane == c);
    CHECK(one[0].s_m == doctest::Approx(s).epsilon(1e-3));
  }

  // A car seen before keeps its id, a car missing has left, a new one gets the next id; two
  // overlapping cars are a traffic-vs-traffic contact.
  w.step_external({at("west.0", major, 36.0, 0.0, "from_west_1"), at("west.1", major, 39.0, 0.0, "from_west_1")}, "");
  cars = w.agents();
  REQUIRE(cars.size() == 2);
  CHECK(cars[0].id == west);
  CHECK(cars[0].s_m == doctest::Approx(36.0).epsilon(1e-6));
  CHECK(cars[1].id > west);
  CHECK(w.counters().despawned == 1);
  CHECK(w.counters().traffic_collisions == 1);
}

TEST_CASE("krauss_update ballistic (SUMO as SMARTS runs it): a car inserted 4.3 m behind a 10 m/s leader rides SUMO's speeds") {
  // SUMO 1.15 with --default.action-step-length 0.1 (the ballistic update), noise-free Krauss cars
  // (accel 2.6, decel 4.5, tau 1, minGap 3.79, maxSpeed 10): the leader at 10 m/s, the follower
  // inserted with departSpeed="max" 4.3 m behind it. SUMO's fcd-output (2 decimals) for the
  // follower, one value per 0.1 s from its insertion:
  const std::vector<double> sumo{6.67, 6.67, 6.69, 6.72, 6.76, 6.82, 6.88, 6.95, 7.02, 7.28, 7.54, 7.80, 8.06, 8.32, 8.58};
  const double s0 = 3.79, gap0 = 4.3, dt = 0.1, lead_s = 200.0;
  const double v_in = krauss_safe_follow_speed_ballistic(gap0 - s0, 0.0, 10.0, 4.5, 4.5, 1.0, dt, true);
  CHECK(v_in == doctest::Approx(6.67).epsilon(0.001));
  const IdmDriver d = column_driver(s0);
  World w(road_scenario(1, 600, "traffic:\n  flows: []\n  driver: {idm: {krauss_update: ballistic, krauss_safe_speed: true, dawdle_sigma: 0.0}}\n"), 5);
  const AgentId lead = w.add_vehicle(0, {}, lead_s, 10.0, d);
  const AgentId car = w.add_vehicle(0, {}, lead_s - 5.0 - gap0, v_in, d);
  std::vector<double> ours{agent_of(w, car).speed_mps};
  for (std::size_t k = 1; k < sumo.size(); ++k) {
    w.step();
    ours.push_back(agent_of(w, car).speed_mps);
  }
  (void)lead;
  // The first 0.8 s are SUMO's to the centimetre per second: insertion at the ballistic safe speed,
  // one step at it, then the ballistic safe speed's slow climb (v + (v1 - v) / tau dt). From 0.9 s
  // SUMO's car accelerates at a_max although that formula still binds (0.18 m/s below SUMO at
  // 0.9 s); what releases it there is not modelled (docs/sumo-world.md), and interplay's keeps
  // climbing along the formula.
  for (std::size_t k = 0; k <= 8; ++k) {
    CAPTURE(k);
    CAPTURE(ours[k]);
    CHECK(std::abs(ours[k] - sumo[k]) <= 0.006);  // fcd-output rounds to 0.01
  }
  for (std::size_t k = 9; k < sumo.size(); ++k) CHECK(ours[k] < sumo[k]);
}
