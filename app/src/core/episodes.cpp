#include "core/episodes.hpp"

#include <filesystem>
#include <map>
#include <stdexcept>

#include "interplay/predictor/cvtr.hpp"
#include "interplay/predictor/oracle.hpp"
#include "core/neural_plugin.hpp"
#include "traffic/sumo_world.hpp"

namespace interplay::app {

std::unique_ptr<sim::Predictor> make_predictor(const std::string& method, const std::string& device) {
  if (method == "cvtr") return std::make_unique<predictor::CvtrPredictor>();
  if (method == "oracle") return std::make_unique<predictor::OraclePredictor>();
  if (method.rfind("neural:", 0) == 0) return neural().load_predictor(method.substr(7), device);
  throw std::runtime_error("unknown predictor \"" + method + "\": expected cvtr, oracle or neural (with --model FILE)");
}

bool is_policy_method(const std::string& method) { return method.rfind("policy:", 0) == 0; }

std::string DriverSpec::label() const { return kind == Kind::kRuleBased ? "rule-based" : "planner " + method_label(predictor); }

std::string method_label(const std::string& m) {
  if (m == "cvtr") return "w/ CVTR";
  if (m == "oracle") return "oracle (privileged: true futures)";
  if (m == "rule") return "rule-based ego";
  if (m.rfind("neural:", 0) == 0) return "neural (" + std::filesystem::path(m.substr(7)).filename().string() + ")";
  if (is_policy_method(m)) return "RL policy (" + std::filesystem::path(m.substr(7)).parent_path().filename().string() + "/" +
                                   std::filesystem::path(m.substr(7)).filename().string() + ")";
  return m;
}

planner::EpisodeDriver DriverSpec::driver() const {
  planner::EpisodeDriver d;
  d.kind = kind == Kind::kRuleBased ? planner::EpisodeDriver::Kind::kRuleBased : planner::EpisodeDriver::Kind::kPlanner;
  d.closed_loop = closed_loop;
  if (kind == Kind::kPlanner && is_policy_method(predictor)) {
    // Each worker its own policy (one torch thread: the workers are the parallelism).
    d.kind = planner::EpisodeDriver::Kind::kCustom;
    d.make_custom = [file = predictor.substr(7)] {
      std::shared_ptr<learn::DrivingPolicy> policy = neural().load_policy(file, 1);
      return std::function<void(sim::Episode&)>([policy](sim::Episode& ep) { policy->drive(ep); });
    };
  } else if (kind == Kind::kPlanner) {
    d.make_predictor = [method = predictor, dev = device] { return make_predictor(method, dev); };
  }
  return d;
}

std::vector<EpisodeSummary> run_episodes(std::shared_ptr<const sim::Scenario> scenario,
                                         const std::vector<std::uint64_t>& seeds, int workers,
                                         const sim::EpisodeParams& params, const DriverSpec& driver,
                                         sim::EpisodeLog* keep_log, std::size_t keep_index, std::vector<PlanTrace>* keep_traces,
                                         const std::function<void(std::size_t)>& progress,
                                         const sim::ExternalTrafficFactory& external) {
  planner::EpisodeRunOptions o;
  o.external = external;
  o.workers = workers;
  o.keep_log = keep_log;
  o.keep_index = keep_index;
  o.keep_traces = keep_traces;
  o.progress = progress;
  return planner::run_episodes(scenario, seeds, params, driver.driver(), o);
}

void check_world_method(const std::string& world, const std::string& method) {
  if (method == "oracle" && world != "interplay")
    throw std::runtime_error("--predictor oracle forks the interplay world at every planning cycle; the " + world +
                             " world's traffic is another process and cannot be forked (use --world interplay)");
}

sim::ExternalTrafficFactory world_traffic(const std::string& world, const std::shared_ptr<const sim::Scenario>& scenario) {
  if (world == "interplay") return {};
  if (world == "sumo") return SumoWorld::factory(std::make_shared<const SumoWorld>(scenario));
  throw std::runtime_error("unknown world \"" + world + "\": expected interplay or sumo");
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
