// Traffic reacts to the ego: with the same traffic seed, a traffic car behaves differently when the
// ego yields than when it goes first (at the junction and at the merge).

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include "interplay/sim/episode.hpp"
#include "test_util.hpp"

using namespace interplay::sim;
using interplay::test::load;

namespace {

// A scripted ego: along its route's centre line at `speed`, stopping before route distance
// `stop_at_m` (infinite: never).
struct ScriptedEgo {
  Polyline line;
  double speed;
  double stop_at_m;

  ScriptedEgo(const Scenario& sc, double v, double stop_at)
      : line(sc.graph.route_centre_line(sc.ego.route, 0.0, sc.graph.lane(sc.ego.route.back()).length_m(), 15.0)),
        speed(v),
        stop_at_m(stop_at) {}

  Trajectory plan(const World& w) const {
    const EgoState e = w.ego_state();
    double s = line.project(e.pose.position).s_m, v = e.speed_mps;
    Trajectory t;
    for (int k = 0; k < Trajectory::kSteps; ++k) {
      const double room = stop_at_m - s;
      const double v_stop = room > 0 ? std::sqrt(2.0 * 3.0 * room) : 0.0;
      const double target = std::min(speed, v_stop);
      v = std::clamp(target, std::max(0.0, v - 0.9), v + 0.4);
      s += v * 0.1;
      const Pose2 p = line.pose(s);
      t.points.push_back({p.position.x, p.position.y, p.heading_rad, v, 0.0});
    }
    return t;
  }
};

// Speeds of every traffic car per step, keyed by id.
std::vector<std::vector<std::pair<AgentId, double>>> run(std::shared_ptr<const Scenario> sc, std::uint64_t seed,
                                                         const ScriptedEgo& ego, int steps) {
  Episode ep(sc);
  ep.reset(seed);
  std::vector<std::vector<std::pair<AgentId, double>>> out;
  for (int k = 0; k < steps && !ep.done(); ++k) {
    ep.step(ego.plan(ep.world()));
    std::vector<std::pair<AgentId, double>> row;
    for (const AgentState& a : ep.world().agents())
      if (!a.is_ego) row.emplace_back(a.id, a.speed_mps);
    out.push_back(row);
  }
  return out;
}

// The largest speed difference of one traffic car between two runs, and the lowest speed it had in each.
struct Difference {
  double max_speed_gap = 0.0;
  double min_speed_yield = 1e9, min_speed_go = 1e9;
};

Difference compare(const std::vector<std::vector<std::pair<AgentId, double>>>& yield_run,
                   const std::vector<std::vector<std::pair<AgentId, double>>>& go_run) {
  Difference d;
  const std::size_t n = std::min(yield_run.size(), go_run.size());
  for (std::size_t k = 0; k < n; ++k)
    for (const auto& [id, v] : yield_run[k])
      for (const auto& [id2, v2] : go_run[k])
        if (id == id2 && std::abs(v - v2) > d.max_speed_gap) {
          d.max_speed_gap = std::abs(v - v2);
          d.min_speed_yield = v;
          d.min_speed_go = v2;
        }
  return d;
}

// The scenario with one flow at a fixed rate range (dense enough that a car meets the ego).
std::shared_ptr<const Scenario> only_flow(Scenario sc, const std::string& flow_id, double rate_min, double rate_max) {
  const auto it = std::find_if(sc.traffic.flows.begin(), sc.traffic.flows.end(),
                               [&](const FlowSpec& f) { return f.id == flow_id; });
  REQUIRE(it != sc.traffic.flows.end());
  sc.traffic.flows = {*it};
  sc.traffic.flows[0].rate_min_vph = rate_min;
  sc.traffic.flows[0].rate_max_vph = rate_max;
  sc.traffic.selection = {1, 1};
  return std::make_shared<const Scenario>(std::move(sc));
}

}  // namespace

TEST_CASE("junction: a priority car brakes for an ego that goes first, not for one that yields") {
  // Only the eastbound outer straight flow; the ego turns left across it.
  const auto sc = only_flow(load("intersection"), "w_straight_outer", 1200, 1500);
  const double line_m = 89.6 - 65.0;  // the ego's stop line, along its route
  const ScriptedEgo yield(*sc, 8.0, line_m - 1.0), go(*sc, 8.0, 1e9);
  bool found = false;
  for (std::uint64_t seed = 0; seed < 40 && !found; ++seed) {
    const Difference d = compare(run(sc, seed, yield, 120), run(sc, seed, go, 120));
    if (d.max_speed_gap > 2.0) {
      found = true;
      CAPTURE(seed);
      CHECK(d.min_speed_go < d.min_speed_yield);  // it slowed down for the ego
    }
  }
  CHECK(found);
}

TEST_CASE("merge: a main-road car slows behind an ego that merges in front of it") {
  const auto sc = only_flow(load("merge"), "lane0", 900, 1200);
  const ScriptedEgo wait(*sc, 10.0, 60.0), merge(*sc, 13.0, 1e9);
  bool found = false;
  for (std::uint64_t seed = 0; seed < 40 && !found; ++seed) {
    const Difference d = compare(run(sc, seed, wait, 150), run(sc, seed, merge, 150));
    if (d.max_speed_gap > 2.0) {
      found = true;
      CAPTURE(seed);
      CHECK(d.min_speed_go < d.min_speed_yield);
    }
  }
  CHECK(found);
}
