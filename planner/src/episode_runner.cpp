#include "interplay/planner/episode_runner.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "interplay/sim/ego_driver.hpp"
#include "interplay/sim/rng.hpp"

namespace interplay::planner {

std::string describe_end(const sim::EpisodeLog& log, const sim::Scenario& sc) {
  std::ostringstream o;
  o << sim::to_string(log.outcome);
  if (log.frames.empty()) return o.str();
  const auto& last = log.frames.back().agents;
  const auto ego = std::find_if(last.begin(), last.end(), [](const sim::AgentState& a) { return a.is_ego; });
  if (ego == last.end()) return o.str();
  if (log.outcome == sim::EpisodeEvent::kCollision && !log.collided_with.empty()) {
    const auto other = std::find_if(last.begin(), last.end(), [&](const sim::AgentState& a) { return a.id == log.collided_with.front(); });
    if (other != last.end()) {
      const sim::Vec2 rel = sim::to_ego_frame(ego->pose, other->pose.position);
      o << " with car " << other->id << (rel.x > 1.0 ? " ahead" : rel.x < -1.0 ? " behind" : " alongside");
    }
  }
  o << " on " << (ego->lane >= 0 ? sc.graph.lane(ego->lane).name : std::string("no lane")) << " at "
    << static_cast<int>(ego->speed_mps * 10) / 10.0 << " m/s";
  return o.str();
}

PlanTrace trace_of(const PlanResult& r, const sim::Observation& obs) {
  PlanTrace t;
  for (const Candidate& c : r.candidates) {
    std::vector<sim::Vec2> line;
    for (const auto& q : c.trajectory.points) line.push_back({q.x_m, q.y_m});
    t.candidates.push_back(line);
  }
  if (r.chosen >= 0) t.chosen = t.candidates[static_cast<std::size_t>(r.chosen)];
  t.costs = r.costs;
  t.explored = r.explored;
  t.emergency = r.emergency;
  const double c = std::cos(obs.frame.heading_rad), s = std::sin(obs.frame.heading_rad);
  for (int a = 0; a < sim::Prediction::kAgents; ++a) {
    if (!r.prediction.valid[static_cast<std::size_t>(a)] || r.chosen < 0) continue;
    const float* f = r.prediction.at(r.chosen, a);
    std::vector<sim::Vec2> line;
    for (int k = 0; k < sim::Prediction::kSteps; ++k)
      line.push_back({obs.frame.position.x + c * f[3 * k] - s * f[3 * k + 1], obs.frame.position.y + s * f[3 * k] + c * f[3 * k + 1]});
    t.predictions.push_back(line);
    t.predicted_ids.push_back(obs.neighbor_ids[static_cast<std::size_t>(a)]);
  }
  return t;
}

int runner_workers(const EpisodeRunOptions& opt, std::size_t seeds) {
  return std::max(1, std::min<int>(opt.workers, static_cast<int>(seeds)));
}

std::vector<EpisodeSummary> run_episodes(const std::shared_ptr<const sim::Scenario>& scenario,
                                         const std::vector<std::uint64_t>& seeds, const sim::EpisodeParams& params,
                                         const EpisodeDriver& driver, const EpisodeRunOptions& opt) {
  const bool planner = driver.kind == EpisodeDriver::Kind::kPlanner, custom = driver.kind == EpisodeDriver::Kind::kCustom;
  if (planner && !driver.make_predictor) throw std::invalid_argument("run_episodes: a planner driver needs a predictor factory");
  if (custom && !driver.make_custom) throw std::invalid_argument("run_episodes: a custom driver needs a factory");
  if (planner) (void)driver.make_predictor();  // a bad model fails here, before any thread starts
  if (custom) (void)driver.make_custom();
  std::vector<EpisodeSummary> out(seeds.size());
  std::vector<std::string> errors(seeds.size());
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> done{0};
  std::mutex progress_mutex;
  auto work = [&](int worker) {
    std::unique_ptr<sim::Predictor> predictor;
    std::function<void(sim::Episode&)> drive;
    try {
      if (planner) predictor = driver.make_predictor();
      if (custom) drive = driver.make_custom();
    } catch (const std::exception& e) {
      for (std::size_t k = next++; k < seeds.size(); k = next++) errors[k] = e.what();
      return;
    }
    for (std::size_t k = next++; k < seeds.size(); k = next++) try {
        sim::Episode ep(scenario, params, opt.external);
        ep.reset(seeds[k]);
        if (custom) {
          drive(ep);
        } else if (!planner) {
          while (!ep.done()) ep.step(sim::rule_based_plan(ep.world()));
        } else {
          // The exploration switch has its own stream, derived from the episode's seed.
          sim::Rng rng(sim::derive_seed(seeds[k], 0x504C414E));
          std::vector<PlanTrace> traces;
          const bool keep = opt.keep_traces && k == opt.keep_index;
          drive_episode(ep, *predictor, driver.closed_loop, rng, [&](const PlanResult& r, const sim::Observation& o) {
            if (opt.on_cycle) opt.on_cycle(ep, r, o, k, worker);
            if (!keep) return;
            traces.push_back(trace_of(r, o));
            traces.back().frame = ep.log().frames.size() - 1;
          });
          if (keep) *opt.keep_traces = std::move(traces);  // written by exactly one worker
        }
        if (opt.on_end) opt.on_end(ep, k, worker);
        const sim::EpisodeLog& log = ep.log();
        EpisodeSummary& s = out[k];
        s.seed = seeds[k];
        s.outcome = log.outcome;
        s.steps = log.ego_steps;
        s.time_s = log.ego_steps * scenario->simulation.step_s;
        s.traffic_collisions = log.traffic_collisions;
        s.vehicles = ep.world().counters().spawned;
        s.log_hash = sim::hash_log(log);
        s.reason = describe_end(log, *scenario);
        if (opt.keep_log && k == opt.keep_index) *opt.keep_log = log;
        if (opt.progress) {
          const std::size_t n = ++done;
          std::lock_guard<std::mutex> lock(progress_mutex);
          opt.progress(n);
        }
      } catch (const std::exception& e) {
        errors[k] = e.what();
      }
  };
  const int workers = runner_workers(opt, seeds.size());
  std::vector<std::thread> pool;
  for (int w = 1; w < workers; ++w) pool.emplace_back(work, w);
  work(0);
  for (auto& th : pool) th.join();
  const auto failed = static_cast<std::size_t>(std::count_if(errors.begin(), errors.end(), [](const std::string& e) { return !e.empty(); }));
  for (std::size_t k = 0; k < seeds.size(); ++k)
    if (!errors[k].empty())
      throw std::runtime_error(scenario->name + ", seed " + std::to_string(seeds[k]) + ": " + errors[k] +
                               (failed > 1 ? " (and " + std::to_string(failed - 1) + " more episodes failed)" : ""));
  return out;
}

}  // namespace interplay::planner
