#include "perf.hpp"

#include <chrono>
#include <random>

namespace interplay::app {

FrenetPerf benchmark_frenet(const sim::Scenario& sc, long queries, std::uint64_t seed) {
  const auto& g = sc.graph;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<sim::Vec2> on_lane, anywhere;
  on_lane.reserve(static_cast<std::size_t>(queries));
  anywhere.reserve(static_cast<std::size_t>(queries));
  const auto n_lanes = g.lanes().size();
  const sim::Aabb b = g.bounds();
  for (long i = 0; i < queries; ++i) {
    const sim::Lane& l = g.lane(static_cast<sim::LaneId>(std::min(n_lanes - 1, static_cast<std::size_t>(unit(rng) * n_lanes))));
    on_lane.push_back(l.centre.position(unit(rng) * l.length_m(), (unit(rng) - 0.5) * 0.98 * l.width_m));
    anywhere.push_back({b.min.x + unit(rng) * (b.max.x - b.min.x), b.min.y + unit(rng) * (b.max.y - b.min.y)});
  }
  using Clock = std::chrono::steady_clock;
  FrenetPerf r;
  r.queries = queries;
  long misses = 0;
  double err = 0.0;
  auto t0 = Clock::now();
  for (const sim::Vec2& p : on_lane) {
    const auto lp = g.project(p);
    if (!lp) {
      ++misses;
      continue;
    }
    err = std::max(err, sim::distance(g.pose_at(lp->lane, lp->s_m, lp->d_m).position, p));
  }
  auto t1 = Clock::now();
  long found = 0;
  for (const sim::Vec2& p : anywhere) found += g.project(p, std::nullopt, 0.0, 5.0).has_value();
  auto t2 = Clock::now();
  (void)found;
  r.on_lane_per_s = static_cast<double>(queries) / std::chrono::duration<double>(t1 - t0).count();
  r.anywhere_per_s = static_cast<double>(queries) / std::chrono::duration<double>(t2 - t1).count();
  r.max_roundtrip_error_m = err;
  r.miss_fraction = static_cast<double>(misses) / static_cast<double>(queries);
  return r;
}

nlohmann::json to_json(const FrenetPerf& p) {
  return {{"queries", p.queries},
          {"on_lane_queries_per_s", p.on_lane_per_s},
          {"anywhere_queries_per_s", p.anywhere_per_s},
          {"max_roundtrip_error_m", p.max_roundtrip_error_m},
          {"miss_fraction", p.miss_fraction}};
}

}  // namespace interplay::app
