#include "interplay/sim/episode.hpp"

#include "interplay/sim/hash.hpp"

#include <cmath>
#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace interplay::sim {

const char* to_string(EpisodeEvent e) {
  switch (e) {
    case EpisodeEvent::kReachedGoal: return "reached_goal";
    case EpisodeEvent::kCollision: return "collision";
    case EpisodeEvent::kOffRoad: return "off_road";
    case EpisodeEvent::kTimeout: return "timeout";
    case EpisodeEvent::kNone: break;
  }
  return "none";
}

namespace {
struct Fnv {
  std::uint64_t h = kFnvOffset;
  void bytes(const void* p, std::size_t n) { h = fnv1a64(p, n, h); }
  void num(double v) { bytes(&v, sizeof v); }
  void num(std::int64_t v) { bytes(&v, sizeof v); }
};
}  // namespace

std::uint64_t hash_log(const EpisodeLog& log) {
  Fnv f;
  f.num(static_cast<std::int64_t>(log.seed));
  for (const FlowRealisation& r : log.flows) {
    f.num(static_cast<std::int64_t>(r.flow));
    f.num(r.rate_vph);
    f.num(r.begin_s);
  }
  for (const EpisodeFrame& fr : log.frames) {
    f.num(static_cast<std::int64_t>(fr.step));
    for (const AgentState& a : fr.agents) {
      f.num(static_cast<std::int64_t>(a.id));
      f.num(a.pose.position.x);
      f.num(a.pose.position.y);
      f.num(a.pose.heading_rad);
      f.num(a.speed_mps);
      f.num(a.accel_mps2);
      f.num(static_cast<std::int64_t>(a.lane));
      f.num(a.s_m);
      f.num(a.d_m);
    }
  }
  f.num(static_cast<std::int64_t>(log.outcome));
  f.num(static_cast<std::int64_t>(log.ego_steps));
  return f.h;
}

Episode::Episode(std::shared_ptr<const Scenario> scenario, EpisodeParams params, ExternalTrafficFactory external)
    : scenario_(std::move(scenario)), params_(params), make_external_(std::move(external)) {}

Episode Episode::fork() const { return fork(log_.frames.size()); }

Episode Episode::fork(std::size_t keep_frames) const {
  if (external_ || (make_external_ && !done_))
    throw std::logic_error("Episode::fork: the SUMO world's traffic is another process and cannot be forked");
  if (!world_) throw std::logic_error("Episode::fork: the episode has not been reset");
  Episode e(scenario_, params_);
  e.world_ = std::make_unique<World>(world_->fork());
  const std::size_t n = log_.frames.size(), keep = std::min(n, std::max<std::size_t>(1, keep_frames)), drop = n - keep;
  e.log_.seed = log_.seed;
  e.log_.scenario = log_.scenario;
  e.log_.flows = log_.flows;
  e.log_.frames.assign(log_.frames.begin() + static_cast<std::ptrdiff_t>(drop), log_.frames.end());
  e.log_.ego_first_frame = log_.ego_first_frame < 0 ? -1 : std::max(0L, log_.ego_first_frame - static_cast<long>(drop));
  e.log_.outcome = log_.outcome;
  e.log_.ego_steps = log_.ego_steps;
  e.log_.collided_with = log_.collided_with;
  e.log_.traffic_collisions = log_.traffic_collisions;
  e.done_ = done_;
  return e;
}

void Episode::step_traffic() {
  if (external_) world_->step_external(external_->step(), external_->ego_id());
  else world_->step();
}

void Episode::record(const Trajectory* plan) {
  EpisodeFrame f;
  f.step = world_->step_count();
  f.time_s = world_->time_s();
  f.ego_present = world_->has_ego();
  f.agents = world_->agents();
  if (plan) f.plan = *plan;
  log_.frames.push_back(std::move(f));
}

StepResult Episode::reset(std::uint64_t seed) {
  external_.reset();  // the last episode's simulator, if it is still running
  world_ = std::make_unique<World>(scenario_, seed, params_.world);
  if (make_external_) {
    external_ = make_external_();
    external_->start(*scenario_, world_->flows(), seed);
  }
  log_ = EpisodeLog{};
  log_.seed = seed;
  log_.scenario = scenario_->name;
  log_.flows = world_->flows();
  done_ = false;
  record(nullptr);
  // Traffic runs alone for the warm-up, then the ego appears.
  const double dt = scenario_->simulation.step_s;
  const long warmup_steps = std::lround(scenario_->ego.start_time_s / dt);
  for (long k = 0; k < warmup_steps; ++k) {
    step_traffic();
    record(nullptr);
  }
  // SMARTS's ego would appear inside a car overlapping its start: wait until it has moved on
  // (at most an episode's length; then the ego takes that car over).
  for (long k = 0; k < scenario_->simulation.episode_steps && world_->start_blocked(); ++k) {
    step_traffic();
    record(nullptr);
  }
  world_->spawn_ego();
  // SMARTS syncs the ego into SUMO after its step: it acts on SUMO's next step.
  if (external_) external_->ego_joined(world_->ego_state(), world_->ego_taken_over(), scenario_->ego.length_m, scenario_->ego.width_m);
  log_.frames.back().ego_present = true;
  log_.frames.back().agents = world_->agents();
  log_.ego_first_frame = static_cast<long>(log_.frames.size()) - 1;
  return check_events();
}

StepResult Episode::step(const Trajectory& plan) {
  if (done_) return {true, log_.outcome};
  // Traffic and the ego decide from the same snapshot: traffic moves, then the ego executes.
  // In the SUMO world the traffic steps with the ego where it was last synced, and the ego's new
  // state is synced after (SMARTS's order: its traffic sees the ego one step late).
  const EgoState before = world_->ego_state();
  step_traffic();
  world_->set_ego(execute_plan(before, plan, params_.execution, scenario_->simulation.step_s));
  if (external_) external_->move_ego(world_->ego_state());
  ++log_.ego_steps;
  record(&plan);
  return check_events();
}

StepResult Episode::check_events() {
  const EgoState ego = world_->ego_state();
  const auto contacts = world_->ego_contacts();
  log_.traffic_collisions = world_->counters().traffic_collisions;
  EpisodeEvent e = EpisodeEvent::kNone;
  if (!contacts.empty()) {
    e = EpisodeEvent::kCollision;
    log_.collided_with = contacts;
  } else if (!scenario_->graph.on_road(ego.pose.position, scenario_->simulation.off_road_margin_m)) {
    e = EpisodeEvent::kOffRoad;
  } else if (distance(ego.pose.position, scenario_->ego.goal) <= scenario_->ego.goal_radius_m) {
    e = EpisodeEvent::kReachedGoal;
  } else if (log_.ego_steps >= scenario_->simulation.episode_steps) {
    e = EpisodeEvent::kTimeout;
  }
  if (e != EpisodeEvent::kNone) {
    done_ = true;
    log_.outcome = e;
    external_.reset();  // nothing is left running once the episode has ended
  }
  return {done_, e};
}

}  // namespace interplay::sim
