#include "traffic/calibrate.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <set>

#include "interplay/sim/lane_change.hpp"
#include "interplay/sim/world.hpp"

namespace interplay::app {

namespace {

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double i = p * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(i));
  const auto hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (i - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

double share_below(const std::vector<double>& v, double x) {
  if (v.empty()) return std::nan("");
  return static_cast<double>(std::count_if(v.begin(), v.end(), [&](double y) { return y < x; })) / static_cast<double>(v.size());
}

}  // namespace

namespace {
double fcd_precision(double x) { return std::round(x * 100.0) / 100.0; }
}  // namespace

void TrafficStats::add(const std::vector<TrafficSample>& samples, double step_s, double sample_every_s) {
  // Both sides are read at the resolution of SUMO's fcd-output (2 decimals, its default
  // precision), so their distributions compare alike: SUMO's car closing in on a standing one
  // approaches its min gap geometrically and reads as standing at it once within 5 mm.
  std::vector<TrafficSample> run = samples;
  for (TrafficSample& s : run) {
    s.pos_m = fcd_precision(s.pos_m);
    s.speed_mps = fcd_precision(s.speed_mps);
  }
  // Per instant (samples are in time order), per road lane, cars sorted by position.
  const long every = std::max(1L, std::lround(sample_every_s / step_s));
  std::map<std::string, double> min_accel, last_speed;
  std::map<std::string, std::string> first_lane, last_road_lane;
  std::map<std::string, Event> strongest;
  std::map<std::string, double> standing;
  std::set<std::string> entered_connector;
  std::size_t a = 0;
  while (a < run.size()) {
    std::size_t b = a;
    while (b < run.size() && run[b].t == run[a].t) ++b;
    const long step = std::lround(run[a].t / step_s);
    std::map<std::string, std::vector<const TrafficSample*>> by_lane;
    for (std::size_t i = a; i < b; ++i) {
      const TrafficSample& s = run[i];
      // The realised acceleration (speed change over the step), as SUMO reports it: a standing
      // car's command to brake is not braking.
      if (const auto last = last_speed.find(s.vehicle); last != last_speed.end()) {
        const double acc = (s.speed_mps - last->second) / step_s;
        auto [it, fresh] = min_accel.emplace(s.vehicle, acc);
        if (fresh || acc < it->second) {
          it->second = acc;
          strongest[s.vehicle] = {runs, s.vehicle, s.lane, s.t, s.pos_m, last->second, acc};
        }
      }
      last_speed[s.vehicle] = s.speed_mps;
      first_lane.emplace(s.vehicle, s.lane);
      if (!s.connector) last_road_lane[s.vehicle] = s.lane;
      if (s.connector) {
        entered_connector.insert(s.vehicle);
        if (s.speed_mps < 0.1) standing[s.vehicle] += step_s;
      } else {
        by_lane[s.lane].push_back(&s);
      }
    }
    if (step % every == 0) {
      for (auto& [lane, cars] : by_lane) {
        std::sort(cars.begin(), cars.end(), [](const TrafficSample* x, const TrafficSample* y) { return x->pos_m < y->pos_m; });
        for (std::size_t k = 0; k < cars.size(); ++k) {
          speeds_mps.push_back(cars[k]->speed_mps);
          if (k + 1 < cars.size()) {
            const double gap = cars[k + 1]->pos_m - cars[k + 1]->length_m - cars[k]->pos_m;
            gaps_m.push_back(gap);
            if (cars[k]->speed_mps > 1.0) headways_s.push_back((cars[k + 1]->pos_m - cars[k]->pos_m) / cars[k]->speed_mps);
          }
        }
      }
    }
    a = b;
  }
  for (const auto& [id, m] : min_accel) {
    ++cars;
    cars_braking_4_5 += m <= -4.5;
    auto& mv = movements[first_lane[id] + ">" + last_road_lane[id]];
    ++mv.cars;
    mv.braking_4_5 += m <= -4.5;
    mv.braking_8 += m <= -8.0;
    if (m <= -8.0) emergencies.push_back(strongest[id]);
    cars_braking_8 += m <= -8.0;
  }
  for (const std::string& id : entered_connector) junction_standing_s.push_back(standing.count(id) ? standing[id] : 0.0);
  ++runs;
}

nlohmann::json TrafficStats::summary() const {
  nlohmann::json j;
  j["cars"] = cars;
  j["gap_samples"] = gaps_m.size();
  j["gap_median_m"] = percentile(gaps_m, 0.5);
  j["gap_p10_m"] = percentile(gaps_m, 0.1);
  j["gap_share_below_15m"] = share_below(gaps_m, 15.0);
  j["headway_median_s"] = percentile(headways_s, 0.5);
  j["speed_p10_mps"] = percentile(speeds_mps, 0.1);
  j["speed_p50_mps"] = percentile(speeds_mps, 0.5);
  j["speed_p90_mps"] = percentile(speeds_mps, 0.9);
  j["hard_braking_4_5_share"] = cars ? static_cast<double>(cars_braking_4_5) / static_cast<double>(cars) : 0.0;
  j["hard_braking_8_share"] = cars ? static_cast<double>(cars_braking_8) / static_cast<double>(cars) : 0.0;
  j["movements"] = nlohmann::json::object();
  for (const auto& [m, n] : movements) j["movements"][m] = {{"cars", n.cars}, {"hard_braking", n.braking_4_5}, {"emergency_braking", n.braking_8}};
  j["junction_cars"] = junction_standing_s.size();
  j["junction_standing_mean_s"] = junction_standing_s.empty() ? 0.0 : [&] {
    double s = 0.0;
    for (double x : junction_standing_s) s += x;
    return s / static_cast<double>(junction_standing_s.size());
  }();
  return j;
}

std::vector<TrafficSample> interplay_traffic(const std::shared_ptr<const sim::Scenario>& sc, std::uint64_t seed, double duration_s,
                                             const sim::WorldOptions& options, long* traffic_collisions) {
  sim::World w(sc, seed, options);
  std::vector<TrafficSample> out;
  const long steps = std::lround(duration_s / sc->simulation.step_s);
  for (long k = 0; k < steps; ++k) {
    w.step();
    const double t = (k + 1) * sc->simulation.step_s;
    for (const sim::AgentState& a : w.agents()) {
      if (a.lane == sim::kNoLane) continue;
      const sim::Lane& l = sc->graph.lane(a.lane);
      out.push_back({t, std::to_string(a.id), l.name, l.is_connector(), a.s_m, a.speed_mps, a.accel_mps2, a.length_m});
    }
  }
  if (traffic_collisions) *traffic_collisions = w.counters().traffic_collisions;
  return out;
}

double ks_distance(std::vector<double> a, std::vector<double> b) {
  if (a.empty() || b.empty()) return std::nan("");
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  std::size_t i = 0, j = 0;
  double d = 0.0;
  while (i < a.size() && j < b.size()) {
    const double x = std::min(a[i], b[j]);
    while (i < a.size() && a[i] <= x) ++i;
    while (j < b.size() && b[j] <= x) ++j;
    d = std::max(d, std::abs(static_cast<double>(i) / static_cast<double>(a.size()) - static_cast<double>(j) / static_cast<double>(b.size())));
  }
  return d;
}

nlohmann::json compare(const nlohmann::json& ours, const nlohmann::json& sumo, const TrafficStats& a, const TrafficStats& b) {
  nlohmann::json rows = nlohmann::json::array();
  const auto row = [&](const char* name, double x, double y, double distance, double aim, const char* unit) {
    rows.push_back({{"statistic", name}, {"interplay", x}, {"sumo", y}, {"distance", distance}, {"aim", aim}, {"unit", unit},
                    {"within_aim", std::isfinite(distance) && distance <= aim}});
  };
  const auto d = [&](const char* key) { return ours.at(key).get<double>() - sumo.at(key).get<double>(); };
  row("gap distribution (KS)", std::nan(""), std::nan(""), ks_distance(a.gaps_m, b.gaps_m), 0.10, "");
  row("headway distribution (KS)", std::nan(""), std::nan(""), ks_distance(a.headways_s, b.headways_s), 0.10, "");
  row("median gap", ours["gap_median_m"], sumo["gap_median_m"], std::abs(d("gap_median_m")), 1.5, "m");
  row("median headway", ours["headway_median_s"], sumo["headway_median_s"], std::abs(d("headway_median_s")), 0.15, "s");
  row("speed p10", ours["speed_p10_mps"], sumo["speed_p10_mps"], std::abs(d("speed_p10_mps")), 0.3, "m/s");
  row("speed p50", ours["speed_p50_mps"], sumo["speed_p50_mps"], std::abs(d("speed_p50_mps")), 0.3, "m/s");
  row("speed p90", ours["speed_p90_mps"], sumo["speed_p90_mps"], std::abs(d("speed_p90_mps")), 0.3, "m/s");
  row("hard braking (<= -4.5 m/s^2), share of cars", ours["hard_braking_4_5_share"], sumo["hard_braking_4_5_share"],
      std::abs(d("hard_braking_4_5_share")), 0.01, "");
  // Krauss's ordinary stop decelerates at exactly its decel (4.5 m/s^2, as late as possible), so
  // the row above counts SUMO's ordinary stops; braking at 8 m/s^2 or harder is the emergency.
  row("emergency braking (<= -8 m/s^2), share of cars", ours["hard_braking_8_share"], sumo["hard_braking_8_share"],
      std::abs(d("hard_braking_8_share")), 0.01, "");
  return rows;
}

}  // namespace interplay::app

namespace interplay::app {

namespace {

// The scenario without traffic: a sweep places its own cars.
std::shared_ptr<const sim::Scenario> empty_of(const sim::Scenario& sc) {
  auto copy = std::make_shared<sim::Scenario>(sc);
  copy->traffic.flows.clear();
  copy->traffic.selection.min_flows = 0;
  copy->traffic.selection.max_flows = 0;
  copy->ego.start_time_s = 0.0;
  return copy;
}

// The sweeps' reacting car: a traffic driver with the scenario's mean values (IDM+, the free-road
// law, ACC coolness and the braking law as traffic has them), noise-free, wanting `v0`.
sim::IdmDriver sweep_driver(const sim::Scenario& sc, double v0) {
  const sim::IdmParams& p = sc.traffic.driver.idm;
  sim::IdmDriver d;
  d.v0_mps = v0;
  d.a_max_mps2 = p.max_accel_mps2.mean();
  d.b_mps2 = p.comfort_decel_mps2.mean();
  d.T_s = p.time_headway_s.mean();
  d.s0_m = p.min_gap_m.mean();
  d.delta = p.delta.mean();
  d.emergency_mps2 = p.emergency_decel_mps2;
  d.plus = p.plus;
  d.free_road = p.free_road;
  d.coolness = p.coolness;
  d.brake_onset = p.brake_onset;
  d.late_braking = p.late_braking;
  return d;
}

double median_of(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}


// A point `u` metres along a lane sequence (front bumper), as (lane, s); past the end, on the last.
std::pair<sim::LaneId, double> along(const sim::LaneGraph& g, const std::vector<sim::LaneId>& lanes, double u) {
  for (std::size_t k = 0; k < lanes.size(); ++k) {
    const double len = g.lane(lanes[k]).length_m();
    if (u <= len || k + 1 == lanes.size()) return {lanes[k], u};
    u -= len;
  }
  return {lanes.back(), u};
}

// One run of a sweep: the scripted car (the ego slot) follows `script` (t -> its state, nullopt to
// stop), and the reacting car's realised deceleration, braking onset (`onset(t)` at the first
// step below kOnsetAccel_mps2) and contact with the scripted car are recorded. The reacting car is
// added by `add` before the step at `add_at_s` (0: before the first).
SweepPoint run_sweep_point(sim::World& w, double add_at_s, const std::function<sim::AgentId()>& add, double v0, double dt, int max_steps,
                           const std::function<std::optional<sim::EgoState>(double)>& script, const std::function<double(double)>& onset) {
  SweepPoint p;
  p.onset_s = std::nan("");
  double last_v = v0;
  std::optional<sim::AgentId> reacting;
  for (int step = 0; step < max_steps; ++step) {
    if (!reacting && step * dt >= add_at_s - 1e-9) reacting = add();
    const double t = (step + 1) * dt;
    const std::optional<sim::EgoState> e = script(t);
    if (!e) break;
    w.set_ego(*e);
    w.step();
    if (!reacting) continue;
    const auto a = w.agent(*reacting);
    if (!a) break;  // it has left
    const double acc = (a->speed_mps - last_v) / dt;
    last_v = a->speed_mps;
    p.min_accel_mps2 = std::min(p.min_accel_mps2, acc);
    if (acc <= kOnsetAccel_mps2 && !std::isfinite(p.onset_s)) p.onset_s = onset(t);
    for (sim::AgentId id : w.ego_contacts()) p.collision |= id == *reacting;
  }
  return p;
}

}  // namespace

nlohmann::json Sweep::summary() const {
  nlohmann::json j{{"name", name}, {"offset_unit", offset_unit}, {"setup", setup}, {"runs", points.size()}};
  std::vector<double> hit, decel, onset;
  for (const SweepPoint& p : points) {
    if (p.collision) hit.push_back(p.offset);
    if (p.min_accel_mps2 <= kOnsetAccel_mps2) decel.push_back(p.min_accel_mps2);
    if (std::isfinite(p.onset_s)) onset.push_back(p.onset_s);
  }
  j["collisions"] = hit.size();
  j["collision_window"] = hit.empty() ? nlohmann::json() : nlohmann::json::array({*std::min_element(hit.begin(), hit.end()),
                                                                                   *std::max_element(hit.begin(), hit.end())});
  j["braking_runs"] = decel.size();
  j["median_min_accel_mps2"] = decel.empty() ? nlohmann::json() : nlohmann::json(median_of(decel));
  j["strongest_accel_mps2"] = decel.empty() ? nlohmann::json() : nlohmann::json(*std::min_element(decel.begin(), decel.end()));
  j["onset_range_s"] = onset.empty() ? nlohmann::json() : nlohmann::json::array({*std::min_element(onset.begin(), onset.end()),
                                                                                 *std::max_element(onset.begin(), onset.end())});
  nlohmann::json pts = nlohmann::json::array();
  for (const SweepPoint& p : points)
    pts.push_back({{"offset", p.offset}, {"min_accel_mps2", p.min_accel_mps2},
                   {"onset_s", std::isfinite(p.onset_s) ? nlohmann::json(p.onset_s) : nlohmann::json()}, {"collision", p.collision}});
  j["points"] = pts;
  return j;
}

std::optional<ForcedEntryPlan> plan_forced_entry(const sim::Scenario& scenario) {
  const auto sc = empty_of(scenario);
  const sim::LaneGraph& g = sc->graph;
  const std::vector<sim::LaneId>& route = sc->ego.route;
  std::set<std::string> major;
  for (const sim::JunctionSpec& j : sc->network.junctions) major.insert(j.major_roads.begin(), j.major_roads.end());
  // The first connector on the ego's route with a crossing it must yield on; the foe a car on a
  // major road going straight on where one is (a minor-road foe yields to the major road itself,
  // and SUMO's car then slows for its own junction whatever the forced car does; a turning foe
  // slows for its turn).
  for (std::size_t k = 1; k < route.size(); ++k) {
    const sim::LaneId C = route[k];
    if (!g.lane(C).is_connector()) continue;
    std::vector<const sim::Conflict*> yields;
    for (const sim::Conflict& c : g.conflicts()) {
      if (c.kind != sim::Conflict::Kind::kCrossing || (c.lane_a != C && c.lane_b != C)) continue;
      const sim::LaneId F = c.lane_a == C ? c.lane_b : c.lane_a;
      if (c.priority != F || g.lane(F).predecessors.empty() || g.lane(F).successors.empty()) continue;
      yields.push_back(&c);
    }
    // Major-road foes first, the fastest movement (straight on) first among them.
    std::stable_sort(yields.begin(), yields.end(), [&](const sim::Conflict* x, const sim::Conflict* y) {
      const auto key = [&](const sim::Conflict* c) {
        const sim::LaneId F = c->lane_a == C ? c->lane_b : c->lane_a;
        return std::make_pair(major.count(g.lane(g.lane(F).predecessors.front()).road) == 0, -g.lane(F).speed_limit_mps);
      };
      return key(x) < key(y);
    });
    for (const sim::Conflict* cp : yields) {
      const sim::Conflict& c = *cp;
      const sim::LaneId F = c.lane_a == C ? c.lane_b : c.lane_a;
      const double my_begin = c.lane_a == C ? c.a_begin_m : c.b_begin_m;
      const double foe_begin = c.lane_a == C ? c.b_begin_m : c.a_begin_m;
      ForcedEntryPlan plan;
      // Its approach: F's entry lane and, while shorter than 250 m, the lanes before it.
      plan.approach = {g.lane(F).predecessors.front()};
      double approach_len = g.lane(plan.approach.front()).length_m();
      while (approach_len < 250.0 && g.lane(plan.approach.front()).predecessors.size() == 1) {
        const sim::LaneId b = g.lane(plan.approach.front()).predecessors.front();
        if (std::find(plan.approach.begin(), plan.approach.end(), b) != plan.approach.end()) break;
        plan.approach.insert(plan.approach.begin(), b);
        approach_len += g.lane(b).length_m();
      }
      const sim::LaneId P = plan.approach.back();
      plan.foe_route = plan.approach;
      plan.foe_route.push_back(F);
      plan.foe_route.push_back(g.lane(F).successors.front());
      plan.v_forced = g.lane(C).speed_limit_mps;
      // no faster than its connector allows (it would brake for the connector's limit, not the forced car)
      plan.v_prio = std::min(g.lane(P).speed_limit_mps, g.lane(F).speed_limit_mps);
      const double length = sc->traffic.vehicle.length_m;
      plan.forced_lanes.assign(route.begin() + static_cast<long>(k) - 1, route.end());
      const double entry_len = g.lane(route[k - 1]).length_m();
      plan.forced_zone_m = entry_len + my_begin;
      plan.prio_zone_m = approach_len + foe_begin;
      // The forced car starts at the start of its lane (SUMO does not insert a car on a minor road
      // closer to its junction than it can stop). The priority car arrives `offset` after it:
      // from the start of its approach, departing later, where that is early enough; else nearer,
      // at the start, if that is still before its line.
      const double t_forced = (plan.forced_zone_m - length) / plan.v_forced;
      const double t_prio_far = (plan.prio_zone_m - length) / plan.v_prio;
      const double dt = sc->simulation.step_s;
      char setup[512];
      std::snprintf(setup, sizeof setup,
                    "a car ignoring its yield on %s at %.2f m/s against one priority car on %s at %.2f m/s; offset = the priority "
                    "car's nominal arrival at the shared zone minus the forced car's (offsets that fit the approaches)",
                    g.lane(C).name.c_str(), plan.v_forced, g.lane(P).name.c_str(), plan.v_prio);
      plan.setup = setup;
      for (double off = -3.0; off <= 4.0 + 1e-9; off += 0.25) {
        ForcedEntryPlan::Run r;
        r.offset = off;
        double u_front = length;
        if (t_forced + off >= t_prio_far) {
          r.prio_depart_s = std::round((t_forced + off - t_prio_far) / dt) * dt;
          r.t_prio_s = r.prio_depart_s + t_prio_far;
        } else {
          u_front = plan.prio_zone_m - (t_forced + off) * plan.v_prio;
          r.t_prio_s = t_forced + off;
        }
        if (u_front > approach_len - 1.0 || r.t_prio_s < 0.5) continue;  // it would start at or past its line
        const auto [start_lane, s_front] = along(g, plan.approach, u_front);
        r.prio_lane = start_lane;
        r.prio_s_m = std::max(s_front, length);
        plan.runs.push_back(r);
      }
      if (!plan.runs.empty()) return plan;
    }
  }
  return std::nullopt;
}

std::optional<Sweep> forced_entry_sweep(const sim::Scenario& scenario, const sim::WorldOptions& options) {
  const std::optional<ForcedEntryPlan> plan = plan_forced_entry(scenario);
  if (!plan) return std::nullopt;
  const auto sc = empty_of(scenario);
  const sim::LaneGraph& g = sc->graph;
  const double length = sc->traffic.vehicle.length_m;
  Sweep sw;
  sw.name = "forced junction entry";
  sw.offset_unit = "s";
  sw.setup = plan->setup;
  for (const ForcedEntryPlan::Run& r : plan->runs) {
    const std::vector<sim::LaneId> its_route(std::find(plan->foe_route.begin(), plan->foe_route.end(), r.prio_lane), plan->foe_route.end());
    sim::World w(sc, 0, options);
    w.spawn_ego();
    const sim::IdmDriver idm = sweep_driver(*sc, plan->v_prio);
    SweepPoint p = run_sweep_point(
        w, r.prio_depart_s, [&] { return w.add_vehicle(r.prio_lane, its_route, r.prio_s_m, plan->v_prio, idm, false); }, plan->v_prio,
        sc->simulation.step_s, 300,
        [&](double t) -> std::optional<sim::EgoState> {
          // The body's centre along the lanes (not the front's lane: placed by the front, the car
          // would stand at the next lane's start while its front is in the first half length).
          const auto [lane, s_centre] = along(g, plan->forced_lanes, 0.5 * length + plan->v_forced * t);
          sim::EgoState e;
          e.pose = g.lane(lane).centre.pose(s_centre, 0.0, true);
          e.speed_mps = plan->v_forced;
          return e;
        },
        [&](double t) { return r.t_prio_s - t; });
    p.offset = r.offset;
    sw.points.push_back(p);
  }
  return sw;
}

namespace {

// The roads a lane sequence drives along, in order (connectors are SUMO's internal lanes).
std::string sumo_edges(const sim::LaneGraph& g, const std::vector<sim::LaneId>& lanes) {
  std::vector<std::string> roads;
  for (sim::LaneId l : lanes) {
    const sim::Lane& lane = g.lane(l);
    if (!lane.is_connector() && (roads.empty() || roads.back() != lane.road)) roads.push_back(lane.road);
  }
  std::string o;
  for (const std::string& r : roads) o += (o.empty() ? "" : " ") + r;
  return o;
}

// A sweep car's vType: a noise-free Krauss car with the driver values of interplay's sweep cars,
// keeping its lane, with `extra` attributes.
std::string sweep_vtype(const sim::Scenario& sc, const char* id, double max_speed, const char* extra) {
  const sim::IdmDriver d = sweep_driver(sc, max_speed);
  const double tau = sc.traffic.flows.empty() ? 1.0 : sc.traffic.flows.front().driver.idm.sumo_tau_s;
  char b[1024];
  std::snprintf(b, sizeof b,
                "  <vType id=\"%s\" carFollowModel=\"Krauss\" accel=\"%.3f\" decel=\"%.3f\" emergencyDecel=\"%.3f\" tau=\"%.3f\" "
                "minGap=\"%.3f\" sigma=\"0\" speedFactor=\"1\" maxSpeed=\"%.3f\" length=\"%.3f\" width=\"%.3f\" "
                "lcStrategic=\"-1\" lcSpeedGain=\"0\" lcKeepRight=\"0\" lcCooperative=\"0\"%s/>\n",
                id, d.a_max_mps2, d.b_mps2, d.emergency_mps2, tau, d.s0_m, max_speed, sc.traffic.vehicle.length_m,
                sc.traffic.vehicle.width_m, extra);
  return b;
}

// A sweep car (its vType has its id) on `lane` with its front at s_front, counted from the lane's
// end (netconvert may trim a road at a junction), driving along `lanes`' roads.
std::string sweep_vehicle(const sim::LaneGraph& g, const char* id, double depart, sim::LaneId lane, double s_front, double speed,
                          const std::vector<sim::LaneId>& lanes) {
  const sim::Lane& l = g.lane(lane);
  char b[1024];
  std::snprintf(b, sizeof b,
                "  <vehicle id=\"%s\" type=\"%s\" depart=\"%.2f\" departLane=\"%d\" departPos=\"%.3f\" departSpeed=\"%.3f\">\n"
                "    <route edges=\"%s\"/>\n  </vehicle>\n",
                id, id, depart, l.index_on_road, -(l.length_m() - s_front), speed, sumo_edges(g, lanes).c_str());
  return b;
}

}  // namespace

SumoForcedRun forced_entry_sumo_run(const sim::Scenario& scenario, const ForcedEntryPlan& plan, const ForcedEntryPlan::Run& run,
                                    bool forced_in_routes) {
  const sim::LaneGraph& g = scenario.graph;
  const double length = scenario.traffic.vehicle.length_m;
  const std::vector<sim::LaneId> prio_lanes(std::find(plan.foe_route.begin(), plan.foe_route.end(), run.prio_lane), plan.foe_route.end());
  const double t_forced = (plan.forced_zone_m - length) / plan.v_forced;
  SumoForcedRun out;
  out.t_prio_s = run.t_prio_s;
  out.end_s = std::max(out.t_prio_s, t_forced) + 10.0;
  out.routes = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<!-- interplay calibrate: forced junction entry, offset " +
               std::to_string(run.offset) + " s -->\n<routes>\n";
  out.routes += sweep_vtype(scenario, kSumoForcedId, plan.v_forced,
                            " jmIgnoreFoeProb=\"1\" jmIgnoreFoeSpeed=\"1000\" jmIgnoreJunctionFoeProb=\"1\"");
  out.routes += sweep_vtype(scenario, kSumoPriorityId, plan.v_prio, "");
  // SUMO wants vehicles in order of departure.
  const std::string forced = sweep_vehicle(g, kSumoForcedId, 0.0, plan.forced_lanes.front(), length, plan.v_forced, plan.forced_lanes);
  const std::string prio = sweep_vehicle(g, kSumoPriorityId, run.prio_depart_s, run.prio_lane, run.prio_s_m, plan.v_prio, prio_lanes);
  out.routes += (forced_in_routes ? forced : std::string()) + prio + "</routes>\n";
  return out;
}

std::string forced_entry_sumo_connections(const std::string& xml, const sim::Scenario& scenario, const ForcedEntryPlan& plan) {
  const sim::LaneGraph& g = scenario.graph;
  const sim::Lane& from = g.lane(plan.forced_lanes.at(0));
  const sim::Lane& to = g.lane(plan.forced_lanes.at(2));
  // export_sumo writes each junction movement as exactly this element.
  const std::string line = "<connection from=\"" + from.road + "\" to=\"" + to.road + "\" fromLane=\"" +
                           std::to_string(from.index_on_road) + "\" toLane=\"" + std::to_string(to.index_on_road) + "\"";
  const auto at = xml.find(line + "/>");
  if (at == std::string::npos) throw std::logic_error("forced_entry_sumo_connections: no connection " + line);
  std::string o = xml;
  o.insert(at + line.size(), " visibility=\"1000\"");
  return o;
}

std::optional<SweepPoint> sumo_forced_entry_point(const std::vector<TrafficSample>& samples, bool collided, double step_s, double offset,
                                                  const SumoForcedRun& run) {
  SweepPoint p;
  p.offset = offset;
  p.onset_s = std::nan("");
  p.collision = collided;
  bool forced_at_start = false, prio_seen = false;
  double last_v = std::nan("");
  for (const TrafficSample& s : samples) {
    if (s.vehicle == kSumoForcedId) forced_at_start |= s.t < 0.5 * step_s;
    if (s.vehicle != kSumoPriorityId) continue;
    prio_seen = true;
    if (std::isfinite(last_v)) {
      const double acc = (s.speed_mps - last_v) / step_s;
      p.min_accel_mps2 = std::min(p.min_accel_mps2, acc);
      if (acc <= kOnsetAccel_mps2 && !std::isfinite(p.onset_s)) p.onset_s = run.t_prio_s - s.t;
    }
    last_v = s.speed_mps;
  }
  if (!forced_at_start || !prio_seen) return std::nullopt;
  return p;
}

std::optional<CutInPlan> plan_cut_in(const sim::Scenario& sc) {
  const sim::LaneGraph& g = sc.graph;
  for (const sim::LaneId L : sc.ego.route) {
    const sim::Lane& lane = g.lane(L);
    if (lane.is_connector() || lane.left == sim::kNoLane || lane.length_m() < 150.0) continue;
    CutInPlan plan;
    plan.lane = L;
    plan.v = lane.speed_limit_mps;
    plan.setup = "a car changing over 3 s from " + g.lane(lane.left).name + " into " + lane.name + " ahead of a follower, both at " +
                 std::to_string(plan.v).substr(0, 5) + " m/s; offset = the gap, bumper to bumper, when the change begins";
    for (double gap = 1.0; gap <= 30.0 + 1e-9; gap += 1.0) plan.gaps.push_back(gap);
    return plan;
  }
  return std::nullopt;
}

std::optional<Sweep> cut_in_sweep(const sim::Scenario& scenario, const sim::WorldOptions& options) {
  const std::optional<CutInPlan> plan = plan_cut_in(scenario);
  if (!plan) return std::nullopt;
  const auto sc = empty_of(scenario);
  const sim::Lane& lane = sc->graph.lane(plan->lane);
  const double v = plan->v, length = sc->traffic.vehicle.length_m;
  Sweep sw;
  sw.name = "cut-in";
  sw.offset_unit = "m";
  sw.setup = plan->setup;
  for (const double gap : plan->gaps) {
    sim::World w(sc, 0, options);
    w.spawn_ego();
    const sim::IdmDriver idm = sweep_driver(*sc, v);
    const double cutter_s0 = plan->follower_s + gap + length;
    SweepPoint p = run_sweep_point(
        w, 0.0, [&] { return w.add_vehicle(plan->lane, {}, plan->follower_s, v, idm, false); }, v, sc->simulation.step_s, plan->steps,
        [&](double t) -> std::optional<sim::EgoState> {
          const double s_front = cutter_s0 + v * t;
          if (s_front > lane.length_m() - 1.0) return std::nullopt;
          sim::EgoState e;
          e.pose = lane.centre.pose(s_front - 0.5 * length, sim::lane_change_offset(lane.width_m, std::min(t / plan->duration_s, 1.0)));
          e.speed_mps = v;
          return e;
        },
        [](double t) { return t; });
    p.offset = gap;
    sw.points.push_back(p);
  }
  return sw;
}

std::string cut_in_sumo_routes(const sim::Scenario& scenario, const CutInPlan& plan, double gap) {
  const sim::LaneGraph& g = scenario.graph;
  const sim::Lane& lane = g.lane(plan.lane);
  char head[160];
  std::snprintf(head, sizeof head, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<!-- interplay calibrate: cut-in, gap %.1f m -->\n", gap);
  return std::string(head) + "<routes>\n" + sweep_vtype(scenario, kSumoFollowerId, plan.v, "") +
         sweep_vtype(scenario, kSumoCutterId, plan.v, "") +
         sweep_vehicle(g, kSumoFollowerId, 0.0, plan.lane, plan.follower_s, plan.v, {plan.lane}) +
         sweep_vehicle(g, kSumoCutterId, 0.0, lane.left, plan.follower_s + gap + scenario.traffic.vehicle.length_m, plan.v, {lane.left}) +
         "</routes>\n";
}

}  // namespace interplay::app
