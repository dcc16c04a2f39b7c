#include "episodes.hpp"

#include <atomic>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <filesystem>

#include "interplay/predictor/cvtr.hpp"
#include "interplay/predictor/neural.hpp"
#include "interplay/sim/ego_driver.hpp"

namespace interplay::app {

std::unique_ptr<sim::Predictor> make_predictor(const std::string& method, const std::string& device) {
  if (method == "cvtr") return std::make_unique<predictor::CvtrPredictor>();
  if (method.rfind("neural:", 0) == 0) {
    const std::string file = method.substr(7);
    predictor::NeuralOptions o;
    o.device = device;
    if (file.size() > 5 && file.substr(file.size() - 5) == ".json") return predictor::NeuralPredictor::from_reference(file, o);
    return predictor::NeuralPredictor::load(file, o);
  }
  throw std::runtime_error("unknown predictor \"" + method + "\": expected cvtr or neural (with --model FILE)");
}

std::string DriverSpec::label() const { return kind == Kind::kRuleBased ? "rule-based" : "planner " + method_label(predictor); }

std::string method_label(const std::string& m) {
  if (m == "cvtr") return "w/ CVTR";
  if (m.rfind("neural:", 0) == 0) return "neural (" + std::filesystem::path(m.substr(7)).filename().string() + ")";
  return m;
}

namespace {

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

PlanTrace trace_of(const planner::PlanResult& r, const sim::Observation& obs) {
  PlanTrace t;
  for (const planner::Candidate& c : r.candidates) {
    std::vector<sim::Vec2> line;
    for (const auto& q : c.trajectory.points) line.push_back({q.x_m, q.y_m});
    t.candidates.push_back(line);
  }
  if (r.chosen >= 0) t.chosen = t.candidates[static_cast<std::size_t>(r.chosen)];
  const double c = std::cos(obs.frame.heading_rad), s = std::sin(obs.frame.heading_rad);
  for (int a = 0; a < sim::Prediction::kAgents; ++a) {
    if (!r.prediction.valid[static_cast<std::size_t>(a)] || r.chosen < 0) continue;
    const float* f = r.prediction.at(r.chosen, a);
    std::vector<sim::Vec2> line;
    for (int k = 0; k < sim::Prediction::kSteps; ++k)
      line.push_back({obs.frame.position.x + c * f[3 * k] - s * f[3 * k + 1], obs.frame.position.y + s * f[3 * k] + c * f[3 * k + 1]});
    t.predictions.push_back(line);
  }
  return t;
}

}  // namespace

std::vector<EpisodeSummary> run_episodes(std::shared_ptr<const sim::Scenario> scenario,
                                         const std::vector<std::uint64_t>& seeds, int workers,
                                         const sim::EpisodeParams& params, const DriverSpec& driver,
                                         sim::EpisodeLog* keep_log, std::size_t keep_index, std::vector<PlanTrace>* keep_traces,
                                         const std::function<void(std::size_t)>& progress) {
  std::vector<EpisodeSummary> out(seeds.size());
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> done{0};
  std::mutex progress_mutex;
  if (driver.kind == DriverSpec::Kind::kPlanner) (void)make_predictor(driver.predictor, driver.device);  // fail before threads start
  // An exception inside a worker would end the process: each episode's is kept and reported after
  // the others have finished, with the scenario and seed it came from.
  std::vector<std::string> errors(seeds.size());
  auto work = [&] {
    std::unique_ptr<sim::Predictor> predictor;
    try {
      if (driver.kind == DriverSpec::Kind::kPlanner) predictor = make_predictor(driver.predictor, driver.device);
    } catch (const std::exception& e) {
      for (std::size_t k = next++; k < seeds.size(); k = next++) errors[k] = e.what();
      return;
    }
    for (std::size_t k = next++; k < seeds.size(); k = next++) try {
      sim::Episode ep(scenario, params);
      ep.reset(seeds[k]);
      if (driver.kind == DriverSpec::Kind::kRuleBased) {
        while (!ep.done()) ep.step(sim::rule_based_plan(ep.world()));
      } else {
        // The exploration switch has its own stream, derived from the episode's seed.
        sim::Rng rng(sim::derive_seed(seeds[k], 0x504C414E));
        std::vector<PlanTrace> traces;
        const bool keep = keep_traces && k == keep_index;
        planner::drive_episode(ep, *predictor, driver.closed_loop, rng, [&](const planner::PlanResult& r, const sim::Observation& o) {
          if (!keep) return;
          traces.push_back(trace_of(r, o));
          traces.back().frame = ep.log().frames.size() - 1;
        });
        if (keep) *keep_traces = std::move(traces);
      }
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
      if (keep_log && k == keep_index) *keep_log = log;  // written by exactly one worker
      if (progress) {
        const std::size_t n = ++done;
        std::lock_guard<std::mutex> lock(progress_mutex);
        progress(n);
      }
    } catch (const std::exception& e) {
      errors[k] = e.what();
    }
  };
  workers = std::max(1, std::min<int>(workers, static_cast<int>(seeds.size())));
  std::vector<std::thread> pool;
  for (int w = 1; w < workers; ++w) pool.emplace_back(work);
  work();
  for (auto& th : pool) th.join();
  std::size_t failed = 0;
  for (const auto& e : errors) failed += !e.empty();
  for (std::size_t k = 0; k < seeds.size(); ++k)
    if (!errors[k].empty())
      throw std::runtime_error(scenario->name + ", seed " + std::to_string(seeds[k]) + ": " + errors[k] +
                               (failed > 1 ? " (and " + std::to_string(failed - 1) + " more episodes failed)" : ""));
  return out;
}

std::vector<EpisodeSummary> run_rule_based(std::shared_ptr<const sim::Scenario> scenario,
                                           const std::vector<std::uint64_t>& seeds, int workers,
                                           const sim::EpisodeParams& params, sim::EpisodeLog* keep_log,
                                           std::size_t keep_index) {
  DriverSpec d;
  d.kind = DriverSpec::Kind::kRuleBased;
  return run_episodes(std::move(scenario), seeds, workers, params, d, keep_log, keep_index);
}

void add_plan_trace(const PlanTrace& t, RenderOptions& o) {
  o.candidates = t.candidates;
  if (!t.chosen.empty()) o.plan = t.chosen;
  o.predictions = t.predictions;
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
  if (f.ego_present && !f.plan.points.empty() && o.plan.empty()) {
    for (const sim::TrajectoryPoint& q : f.plan.points) o.plan.push_back({q.x_m, q.y_m});
  }
  return o;
}

}  // namespace interplay::app
