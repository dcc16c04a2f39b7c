#include "interplay/sim/benchmark.hpp"

#include <algorithm>
#include <chrono>
#include <random>

#include "interplay/sim/world.hpp"
#include "lane_graph_builder.hpp"

namespace interplay::sim {

FrenetPerf benchmark_frenet(const Scenario& sc, long queries, std::uint64_t seed) {
  const auto& g = sc.graph;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Vec2> on_lane, anywhere;
  on_lane.reserve(static_cast<std::size_t>(queries));
  anywhere.reserve(static_cast<std::size_t>(queries));
  const auto n_lanes = g.lanes().size();
  const Aabb b = g.bounds();
  for (long i = 0; i < queries; ++i) {
    const Lane& l = g.lane(static_cast<LaneId>(std::min(n_lanes - 1, static_cast<std::size_t>(unit(rng) * n_lanes))));
    on_lane.push_back(l.centre.position(unit(rng) * l.length_m(), (unit(rng) - 0.5) * 0.98 * l.width_m));
    anywhere.push_back({b.min.x + unit(rng) * (b.max.x - b.min.x), b.min.y + unit(rng) * (b.max.y - b.min.y)});
  }
  using Clock = std::chrono::steady_clock;
  FrenetPerf r;
  r.queries = queries;
  long misses = 0;
  double err = 0.0;
  auto t0 = Clock::now();
  for (const Vec2& p : on_lane) {
    const auto lp = g.project(p);
    if (!lp) {
      ++misses;
      continue;
    }
    err = std::max(err, distance(g.pose_at(lp->lane, lp->s_m, lp->d_m).position, p));
  }
  auto t1 = Clock::now();
  long found = 0;
  for (const Vec2& p : anywhere) found += g.project(p, std::nullopt, 0.0, 5.0).has_value();
  auto t2 = Clock::now();
  (void)found;
  r.on_lane_per_s = static_cast<double>(queries) / std::chrono::duration<double>(t1 - t0).count();
  r.anywhere_per_s = static_cast<double>(queries) / std::chrono::duration<double>(t2 - t1).count();
  r.max_roundtrip_error_m = err;
  r.miss_fraction = static_cast<double>(misses) / static_cast<double>(queries);
  return r;
}

SimPerf benchmark_sim(int vehicles, long steps, bool collisions, std::uint64_t seed, const DriverParams& driver) {
  auto sc = std::make_shared<Scenario>();
  sc->traffic.driver = driver;
  sc->name = "perf-straight";
  const double length = vehicles >= 500 ? 20000.0 : 2000.0;
  RoadSpec road;
  road.id = "road";
  road.start = {0.0, 0.0};
  road.lane_widths_m = {3.2, 3.2, 3.2};
  road.speed_limits_mps = {30.0, 30.0, 30.0};
  road.segments.push_back({SegmentSpec::Kind::kStraight, length, 0.0, 0.0, {}, {}});
  sc->network.roads.push_back(road);
  // Periodic boundary: each lane is its own successor, so N stays constant and cars near the end
  // see the cars near the start as leaders (the standard closed benchmark road).
  std::vector<Lane> lanes = build_lane_graph(sc->network).lanes();
  for (Lane& l : lanes) {
    l.successors = {l.id};
    l.predecessors = {l.id};
  }
  sc->graph = LaneGraph(std::move(lanes), {});
  WorldOptions opts;
  opts.collisions = collisions;
  World world(sc, seed, opts);
  // Cars spread evenly over the three lanes, desired speeds 18..30 m/s so that MOBIL has work.
  const int per_lane = (vehicles + 2) / 3;
  const double spacing = length / per_lane;
  int placed = 0;
  for (int lane = 0; lane < 3 && placed < vehicles; ++lane)
    for (int k = 0; k < per_lane && placed < vehicles; ++k, ++placed) {
      IdmDriver idm;
      idm.v0_mps = 18.0 + 12.0 * ((placed * 7919) % 100) / 99.0;
      const double s = spacing * (k + 0.5) + lane * spacing / 3.0;
      world.add_vehicle(static_cast<LaneId>(lane), {}, std::min(s, length - 1.0), 0.8 * idm.v0_mps, idm, true);
    }
  using Clock = std::chrono::steady_clock;
  for (int k = 0; k < 50; ++k) world.step();  // settle caches and the first lane changes
  const auto t0 = Clock::now();
  for (long k = 0; k < steps; ++k) world.step();
  const double secs = std::chrono::duration<double>(Clock::now() - t0).count();
  SimPerf p;
  p.vehicles = static_cast<int>(world.vehicle_count());
  p.road_length_m = length;
  p.steps = steps;
  p.collisions = collisions;
  p.seconds = secs;
  p.steps_per_s = static_cast<double>(steps) / secs;
  p.vehicle_updates_per_s = p.steps_per_s * p.vehicles;
  p.ns_per_vehicle_update = 1e9 / p.vehicle_updates_per_s;
  p.lane_changes = world.counters().lane_changes;
  p.traffic_collisions = world.counters().traffic_collisions;
  return p;
}

}  // namespace interplay::sim
