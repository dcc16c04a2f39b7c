#include "episodes.hpp"

#include <atomic>
#include <map>
#include <thread>

#include "interplay/sim/ego_driver.hpp"

namespace interplay::app {

std::vector<EpisodeSummary> run_rule_based(std::shared_ptr<const sim::Scenario> scenario,
                                           const std::vector<std::uint64_t>& seeds, int workers,
                                           const sim::EpisodeParams& params, sim::EpisodeLog* keep_log,
                                           std::size_t keep_index) {
  std::vector<EpisodeSummary> out(seeds.size());
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t k = next++; k < seeds.size(); k = next++) {
      sim::Episode ep(scenario, params);
      ep.reset(seeds[k]);
      while (!ep.done()) ep.step(sim::rule_based_plan(ep.world()));
      const sim::EpisodeLog& log = ep.log();
      EpisodeSummary& s = out[k];
      s.seed = seeds[k];
      s.outcome = log.outcome;
      s.steps = log.ego_steps;
      s.time_s = log.ego_steps * scenario->simulation.step_s;
      s.traffic_collisions = log.traffic_collisions;
      s.vehicles = ep.world().counters().spawned;
      s.log_hash = sim::hash_log(log);
      if (keep_log && k == keep_index) *keep_log = log;  // written by exactly one worker
    }
  };
  workers = std::max(1, std::min<int>(workers, static_cast<int>(seeds.size())));
  std::vector<std::thread> pool;
  for (int w = 1; w < workers; ++w) pool.emplace_back(work);
  work();
  for (auto& th : pool) th.join();
  return out;
}

RenderOptions scene_from_log(const sim::EpisodeLog& log, std::size_t frame, RenderOptions o) {
  if (log.frames.empty()) return o;
  frame = std::min(frame, log.frames.size() - 1);
  std::map<sim::AgentId, Trail> trails;
  const std::size_t first = log.ego_first_frame >= 0 ? static_cast<std::size_t>(log.ego_first_frame) : 0;
  for (std::size_t k = std::min(first, frame); k <= frame; ++k)
    for (const sim::AgentState& a : log.frames[k].agents) {
      Trail& t = trails[a.id];
      t.is_ego = a.is_ego;
      t.points.push_back(a.pose.position);
    }
  for (auto& [id, t] : trails)
    if (t.points.size() > 1) o.trails.push_back(std::move(t));
  for (const sim::AgentState& a : log.frames[frame].agents)
    o.vehicles.push_back({a.pose, a.length_m, a.width_m, a.is_ego});
  const sim::EpisodeFrame& f = log.frames[frame];
  if (f.ego_present && !f.plan.points.empty()) {
    for (const sim::TrajectoryPoint& q : f.plan.points) o.plan.push_back({q.x_m, q.y_m});
  }
  return o;
}

}  // namespace interplay::app
