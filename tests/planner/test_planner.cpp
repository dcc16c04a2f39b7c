#include <doctest/doctest.h>

#include <cmath>
#include <functional>

#include "interplay/planner/candidates.hpp"
#include "interplay/planner/cost.hpp"
#include "interplay/planner/episode_runner.hpp"
#include "interplay/planner/planner.hpp"
#include "interplay/predictor/cvtr.hpp"
#include "interplay/predictor/oracle.hpp"
#include "interplay/sim/observation.hpp"
#include "lane_graph_builder.hpp"
#include "interplay/sim/polynomial.hpp"
#include "interplay/sim/scenario.hpp"

using namespace interplay;
using sim::Polynomial1d;

namespace {

constexpr double kTol = 1e-9;

// A one-road scenario built in code: `lanes` lanes, one arc of radius R (or straight when R = 0).
sim::Scenario road(int lanes, double radius, double angle_deg, double length) {
  sim::Scenario sc;
  sim::RoadSpec r;
  r.id = "r";
  r.start = {0, 0};
  r.lane_widths_m.assign(static_cast<std::size_t>(lanes), 3.2);
  r.speed_limits_mps.assign(static_cast<std::size_t>(lanes), 13.89);
  if (radius > 0) r.segments.push_back({sim::SegmentSpec::Kind::kArc, 0, radius, sim::deg_to_rad(angle_deg), {}, {}});
  else r.segments.push_back({sim::SegmentSpec::Kind::kStraight, length, 0, 0, {}, {}});
  sc.network.roads.push_back(r);
  sc.graph = sim::build_lane_graph(sc.network);
  sc.ego.goal_lane = 0;
  sc.ego.route = {0};
  return sc;
}

// An observation with only the ego's reference paths and the ego frame set.
sim::Observation observation_on(const sim::Scenario& sc, const sim::Pose2& ego, std::vector<sim::LaneId> lanes) {
  sim::Observation obs;
  obs.frame = ego;
  for (sim::LaneId l : lanes) {
    const double s = sc.graph.project_on_lane(l, ego.position).s_m;
    obs.reference_paths.push_back(sim::build_reference_path(sc.graph, l, s, 5.0, 120.0));
  }
  return obs;
}

// A prediction where agent 0 follows `path(t)` (ego frame) for every candidate.
sim::Prediction one_agent(int candidates, const std::function<sim::Pose2(double)>& path) {
  sim::Prediction p;
  p.candidates = candidates;
  p.shared = true;
  p.data.assign(5 * 30 * 3, 0.0f);
  p.valid[0] = true;
  for (int t = 0; t < 30; ++t) {
    const sim::Pose2 q = path((t + 1) * 0.1);
    p.data[static_cast<std::size_t>(3 * t)] = static_cast<float>(q.position.x);
    p.data[static_cast<std::size_t>(3 * t + 1)] = static_cast<float>(q.position.y);
    p.data[static_cast<std::size_t>(3 * t + 2)] = static_cast<float>(q.heading_rad);
  }
  return p;
}

}  // namespace

TEST_CASE("polynomials meet their boundary conditions") {
  const Polynomial1d q = Polynomial1d::quintic(1.5, -0.4, 0.3, 0.0, 0.0, 0.0, 2.5);
  CHECK(q.position(0) == doctest::Approx(1.5).epsilon(kTol));
  CHECK(q.velocity(0) == doctest::Approx(-0.4).epsilon(kTol));
  CHECK(q.acceleration(0) == doctest::Approx(0.3).epsilon(kTol));
  CHECK(std::abs(q.position(2.5)) < 1e-9);
  CHECK(std::abs(q.velocity(2.5)) < 1e-9);
  CHECK(std::abs(q.acceleration(2.5)) < 1e-9);
  const Polynomial1d c = Polynomial1d::cubic_speed(0.0, 10.0, 1.0, 4.0, 3.0);
  CHECK(c.velocity(0) == doctest::Approx(10.0).epsilon(kTol));
  CHECK(c.acceleration(0) == doctest::Approx(1.0).epsilon(kTol));
  CHECK(c.velocity(3.0) == doctest::Approx(4.0).epsilon(kTol));
  CHECK(std::abs(c.acceleration(3.0)) < 1e-9);
  CHECK(c.velocity(5.0) == doctest::Approx(4.0).epsilon(kTol));  // then constant
  const Polynomial1d k = Polynomial1d::quartic_velocity(0.0, 8.0, -2.0, 2.0, -2.0, 3.0);
  CHECK(k.velocity(3.0) == doctest::Approx(2.0).epsilon(kTol));
  CHECK(k.jerk(1.0) == doctest::Approx(0.0).epsilon(kTol));  // constant deceleration: no jerk
}

TEST_CASE("candidates: 7 per reference path plus emergency braking; on a curved lane they stay on it") {
  const sim::Scenario sc = road(2, 60.0, 90.0, 0.0);
  const sim::Pose2 start = sc.graph.pose_at(0, 10.0);
  const sim::EgoState ego{start, 10.0, 0.0, 0.0, 0.0};
  const sim::Observation obs = observation_on(sc, start, {0, 1});
  planner::SamplingParams p;
  const auto cands = planner::generate_candidates(obs, ego, sc.graph, p);
  REQUIRE(cands.size() == 2 * 7 + 1);
  CHECK(cands.back().emergency);
  // The accel-0 candidate on the ego's own lane: every point on the lane's arc (radius 60 about
  // the arc centre), 1 m apart at 10 m/s.
  const planner::Candidate& keep = cands[3];
  CHECK(keep.path == 0);
  CHECK(keep.accel_option_mps2 == 0.0);
  const sim::Vec2 centre{0.0, 60.0};
  for (std::size_t t = 0; t < keep.trajectory.points.size(); ++t) {
    const auto& q = keep.trajectory.points[t];
    CHECK(sim::distance({q.x_m, q.y_m}, centre) == doctest::Approx(60.0).epsilon(1e-5));
    CHECK(q.speed_mps == doctest::Approx(10.0).epsilon(1e-9));
    if (t > 0) {
      const auto& r = keep.trajectory.points[t - 1];
      CHECK(sim::distance({q.x_m, q.y_m}, {r.x_m, r.y_m}) == doctest::Approx(1.0).epsilon(1e-3));
    }
  }
  // A candidate on the neighbour lane ends there (3.2 m to the left), heading along the arc.
  const auto& end = cands[7 + 3].trajectory.points.back();
  CHECK(sim::distance({end.x_m, end.y_m}, centre) == doctest::Approx(60.0 - 3.2).epsilon(1e-3));
  // Target speeds clipped to [0, 16] (the authors'), reached in (target - v) / a: from 10 m/s the
  // -5 option stops after 2 s, the +4 option is at 16 m/s after 1.5 s.
  for (const auto& c : cands)
    for (const auto& q : c.trajectory.points) {
      CHECK(q.speed_mps >= 0.0);
      CHECK(q.speed_mps <= 16.0 + 1e-9);
    }
  CHECK(cands[0].trajectory.points[18].speed_mps > 0.0);   // t = 1.9 s
  CHECK(cands[0].trajectory.points[19].speed_mps == doctest::Approx(0.0).epsilon(1e-9));  // t = 2.0 s
  CHECK(cands[6].trajectory.points[14].speed_mps == doctest::Approx(16.0).epsilon(1e-9));  // t = 1.5 s
  // interplay's earlier sampling: capped at the lane limit, always 3 s.
  planner::SamplingParams capped;
  capped.cap_at_lane_limit = true;
  capped.max_speed_mps = 13.89;
  capped.speed_timing = planner::SpeedTiming::kFixed;
  for (const auto& c : planner::generate_candidates(obs, ego, sc.graph, capped))
    for (const auto& q : c.trajectory.points) CHECK(q.speed_mps <= 13.89 + 1e-9);
  // Emergency braking: constant deceleration, so zero jerk.
  for (double j : cands.back().jerk_mps3) CHECK(j == doctest::Approx(0.0).epsilon(1e-9));
}

TEST_CASE("cost features (interplay's definitions) on hand-built cases") {
  const sim::Scenario sc = road(1, 0.0, 0.0, 300.0);
  const sim::Pose2 start{{20.0, 0.0}, 0.0};
  const sim::EgoState ego{start, 10.0, 0.0, 0.0, 0.0};
  const sim::Observation obs = observation_on(sc, start, {0});
  const auto cands = planner::generate_candidates(obs, ego, sc.graph, {});
  const planner::Candidate& cruise = cands[3];  // accel option 0 at 10 m/s: constant speed
  const sim::ReferencePath& path = obs.reference_paths[0];
  planner::CostParams p;
  p.features = planner::CostFeatures::kInterplay;
  planner::PathGoal goal;
  goal.ends_at_goal = true;
  // A head-on car in the ego's lane collides.
  const auto head_on = one_agent(static_cast<int>(cands.size()), [](double t) { return sim::Pose2{{40.0 - 10.0 * t, 0.0}, M_PI}; });
  const planner::CostBreakdown hit = planner::evaluate(cruise, 3, head_on, obs.frame, path, goal, p);
  CHECK(hit.collision == 1.0);
  CHECK(hit.time_to_collision > 0.0);
  CHECK(hit.distance_to_agents > 0.0);
  // A far car costs nothing for safety.
  const auto far = one_agent(static_cast<int>(cands.size()), [](double t) { return sim::Pose2{{200.0 + 10.0 * t, 50.0}, 0.0}; });
  const planner::CostBreakdown safe = planner::evaluate(cruise, 3, far, obs.frame, path, goal, p);
  CHECK(safe.collision == 0.0);
  CHECK(safe.distance_to_agents == 0.0);
  CHECK(safe.time_to_collision == 0.0);
  // Constant speed: no jerk; speed deviation = limit - 10.
  CHECK(safe.jerk == doctest::Approx(0.0).epsilon(1e-9));
  CHECK(safe.speed == doctest::Approx(13.89 - 10.0).epsilon(1e-6));
  CHECK(safe.lateral_accel == doctest::Approx(0.0).epsilon(1e-9));
  // A slower car ahead in the lane: a time to collision below the threshold.
  const auto slow = one_agent(static_cast<int>(cands.size()), [](double t) { return sim::Pose2{{18.0 + 2.0 * t, 0.0}, 0.0}; });
  const planner::CostBreakdown close = planner::evaluate(cruise, 3, slow, obs.frame, path, goal, p);
  CHECK(close.time_to_collision > 0.5);
  // Lane changes still needed count 3.2 m each; exploration drops the safety terms from the total.
  planner::PathGoal two;
  two.lane_changes = 2;
  two.ends_at_goal = true;
  const planner::CostBreakdown off = planner::evaluate(cruise, 3, head_on, obs.frame, path, two, p, false);
  CHECK(off.target == doctest::Approx(6.4));
  CHECK(off.total == doctest::Approx(off.target + 0.5 * off.speed + 0.1 * off.jerk + 0.1 * off.lateral_accel));
}

TEST_CASE("cost features (the authors' definitions): values computed by hand from planner.py's formulas") {
  const sim::Scenario sc = road(2, 0.0, 0.0, 300.0);
  const sim::Pose2 start{{20.0, 0.0}, 0.0};
  const sim::EgoState ego{start, 10.0, 0.0, 0.0, 0.0};
  const sim::Observation obs = observation_on(sc, start, {0, 1});
  const auto cands = planner::generate_candidates(obs, ego, sc.graph, {});
  const planner::Candidate& cruise = cands[3];  // lane 0, accel option 0 at 10 m/s
  REQUIRE(cruise.path == 0);
  const sim::ReferencePath& path = obs.reference_paths[0];
  const planner::CostParams p;  // authors by default
  REQUIRE(p.features == planner::CostFeatures::kAuthors);
  const int K = static_cast<int>(cands.size());
  // d2g: the goal 100 m ahead on lane 1 (3.2 m left): lane 1's first 50 m come to 50 m of it,
  // lane 0's to hypot(50, 3.2); the best path costs 0.
  const auto goals = planner::path_goals(obs, sc.graph, 1, {120.0, 3.2}, 50.0);
  REQUIRE(goals.size() == 2);
  CHECK(goals[1].goal_distance_m == doctest::Approx(0.0).epsilon(1e-9));
  CHECK(goals[0].goal_distance_m == doctest::Approx(std::hypot(50.0, 3.2) - 50.0).epsilon(1e-3));
  // A car in the next lane keeping pace 3.2 m to the side: neither a collision nor in d2a's corridor.
  const auto beside = one_agent(K, [](double t) { return sim::Pose2{{1.0 + 10.0 * t, 3.2}, 0.0}; });
  const planner::CostBreakdown side = planner::evaluate(cruise, 3, beside, obs.frame, path, goals[0], p);
  CHECK(side.collision == 0.0);
  CHECK(side.time_to_collision == 0.0);
  CHECK(side.distance_to_agents == doctest::Approx(std::exp(-0.3 * 400.0)));
  // Speed: mean |v - limit| / limit; constant speed on a straight: no jerk, no lateral acceleration.
  CHECK(side.speed == doctest::Approx((13.89 - 10.0) / 13.89).epsilon(1e-6));
  CHECK(side.jerk == doctest::Approx(0.0).epsilon(1e-6));
  CHECK(side.lateral_accel == doctest::Approx(0.0).epsilon(1e-6));
  CHECK(side.target == doctest::Approx(std::hypot(50.0, 3.2) - 50.0).epsilon(1e-3));
  // Head-on in the lane (ego frame x = 40 - 10 t, the ego at 10 t): within 5 m first at t = 1.8 s
  // (4 m): collision, ttc = 1 - 1.8 / 3, d2a = exp(-0.3 (4 - 3)^2).
  const auto head_on = one_agent(K, [](double t) { return sim::Pose2{{40.0 - 10.0 * t, 0.0}, M_PI}; });
  const planner::CostBreakdown hit = planner::evaluate(cruise, 3, head_on, obs.frame, path, goals[0], p);
  CHECK(hit.collision == 1.0);
  CHECK(hit.time_to_collision == doctest::Approx(1.0 - 1.8 / 3.0).epsilon(1e-9));
  CHECK(hit.distance_to_agents == doctest::Approx(std::exp(-0.3)).epsilon(1e-4));
  CHECK(hit.total == doctest::Approx(hit.target + 0.5 * hit.speed + 0.1 * hit.jerk + 0.1 * hit.lateral_accel +
                                     1.0 * hit.distance_to_agents + 5.0 * hit.time_to_collision + 10.0 * hit.collision));
  // A car standing just behind the ego projects before the path's start: not checked (theirs: None).
  const auto behind = one_agent(K, [](double) { return sim::Pose2{{-3.0, 0.0}, 0.0}; });
  CHECK(planner::evaluate(cruise, 3, behind, obs.frame, path, goals[0], p).collision == 0.0);
  // Exploration: the safety terms leave the total.
  const planner::CostBreakdown off = planner::evaluate(cruise, 3, head_on, obs.frame, path, goals[0], p, false);
  CHECK(off.total == doctest::Approx(off.target + 0.5 * off.speed + 0.1 * off.jerk + 0.1 * off.lateral_accel));
}

TEST_CASE("executed-segment cost (the RL reward): the authors' formulas on realised states, by hand") {
  const sim::Scenario sc = road(2, 0.0, 0.0, 300.0);
  const sim::Pose2 start{{20.0, 0.0}, 0.0};
  const sim::Observation obs = observation_on(sc, start, {0, 1});
  const sim::ReferencePath& path = obs.reference_paths[0];
  const planner::CostParams p;
  const auto goals = planner::path_goals(obs, sc.graph, 1, {120.0, 3.2}, 50.0);
  // Three states before the segment and five executed, at 10 m/s along the lane (x = 20 + 10 t).
  planner::ExecutedSegment seg;
  seg.history = 3;
  for (int k = -2; k <= 5; ++k) {
    sim::TrajectoryPoint q;
    q.x_m = 20.0 + 1.0 * k;
    q.speed_mps = 10.0;
    seg.states.push_back(q);
  }
  // A car standing at x = 29: the executed states at x = 21 ... 25 reach the check radius (5 m)
  // at x = 24 and the Frenet window (|ds| < 5, |dd| < 2.5) at x = 25, 4 m from it.
  for (int t = 0; t < 5; ++t) {
    seg.agents.push_back({{29.0, 0.0}});
    seg.speed_limit_mps.push_back(13.89);
  }
  const planner::CostBreakdown b = planner::segment_cost(seg, path, goals[0], p);
  CHECK(b.target == doctest::Approx(std::hypot(50.0, 3.2) - 50.0).epsilon(1e-3));
  CHECK(b.speed == doctest::Approx((13.89 - 10.0) / 13.89).epsilon(1e-9));
  CHECK(b.jerk == doctest::Approx(0.0).epsilon(1e-9));
  CHECK(b.lateral_accel == doctest::Approx(0.0).epsilon(1e-9));
  // Step index 4 (the fifth executed state, x = 25, 4 m from the car) is the first inside
  // |ds| < 5: ttc = 1 - 5 x 0.1 / 3; the nearest in the corridor up to it is 4 m.
  CHECK(b.time_to_collision == doctest::Approx(1.0 - 0.5 / 3.0).epsilon(1e-9));
  CHECK(b.distance_to_agents == doctest::Approx(std::exp(-0.3 * 1.0)).epsilon(1e-9));
  CHECK(b.collision == 0.0);  // only the simulator's contact counts
  seg.collided = true;
  const planner::CostBreakdown hit = planner::segment_cost(seg, path, goals[0], p);
  CHECK(hit.collision == 1.0);
  CHECK(hit.total == doctest::Approx(hit.target + 0.5 * hit.speed + 0.1 * hit.jerk + 0.1 * hit.lateral_accel +
                                     1.0 * hit.distance_to_agents + 5.0 * hit.time_to_collision + 10.0 * hit.collision));
  // Braking by 1 m/s per step over the segment: the finite differences give the jerk only where
  // the deceleration starts (the history was at constant speed).
  planner::ExecutedSegment brake = seg;
  brake.agents.assign(5, {});
  double x = 20.0, v = 10.0;
  for (int t = 0; t < 5; ++t) {
    v -= 1.0;
    x += v * 0.1;
    brake.states[static_cast<std::size_t>(3 + t)].x_m = x;
    brake.states[static_cast<std::size_t>(3 + t)].speed_mps = v;
  }
  const planner::CostBreakdown bb = planner::segment_cost(brake, path, goals[0], p);
  // lon speeds from positions: 10, 10, 9, 8, 7, 6, 5 -> second differences 1 then 0 x 4, over
  // dt^2: |jerk| 100 once among the 5 terms ending on executed states; / 10 (comfort scale).
  CHECK(bb.jerk == doctest::Approx(100.0 / 5.0 / 10.0).epsilon(1e-6));
  CHECK(bb.distance_to_agents == doctest::Approx(std::exp(-0.3 * 400.0)));  // nobody in the corridor
  CHECK(bb.time_to_collision == 0.0);
  CHECK_THROWS_AS(planner::segment_cost(planner::ExecutedSegment{}, path, goals[0], p), std::invalid_argument);
}

TEST_CASE("candidate_to_speed: the generator's cubic to an exact target on a chosen path; occupied_path") {
  const sim::Scenario sc = road(2, 0.0, 0.0, 300.0);
  const sim::Pose2 start{{20.0, 0.0}, 0.0};
  const sim::EgoState ego{start, 10.0, 0.0, 0.0, 0.0};
  const sim::Observation obs = observation_on(sc, start, {0, 1});
  CHECK(planner::occupied_path(obs, start.position) == 0);
  CHECK(planner::occupied_path(obs, {30.0, 3.0}) == 1);
  const auto cands = planner::generate_candidates(obs, ego, sc.graph, {});
  // Every unclipped candidate is an action: option +1 m/s^2 on lane 1 = target 13 m/s there.
  const planner::Candidate c = planner::candidate_to_speed(obs, ego, sc.graph, {}, 1, 13.0);
  const planner::Candidate& same = cands[7 + 4];
  REQUIRE(same.path == 1);
  REQUIRE(same.accel_option_mps2 == 1.0);
  REQUIRE(c.trajectory.points.size() == same.trajectory.points.size());
  for (std::size_t t = 0; t < c.trajectory.points.size(); ++t) {
    CHECK(c.trajectory.points[t].x_m == doctest::Approx(same.trajectory.points[t].x_m).epsilon(1e-12));
    CHECK(c.trajectory.points[t].y_m == doctest::Approx(same.trajectory.points[t].y_m).epsilon(1e-12));
  }
  CHECK(c.trajectory.points.back().speed_mps == doctest::Approx(13.0).epsilon(1e-9));
  // Above the planner's 16 m/s clip the target is kept; below 0 it is a stop.
  CHECK(planner::candidate_to_speed(obs, ego, sc.graph, {}, 0, 20.0).target_speed_mps == 20.0);
  CHECK(planner::candidate_to_speed(obs, ego, sc.graph, {}, 0, -3.0).target_speed_mps == 0.0);
  CHECK_THROWS_AS(planner::candidate_to_speed(obs, ego, sc.graph, {}, 2, 5.0), std::out_of_range);
}

TEST_CASE("CVTR: an agent on a constant turn stays on its circle") {
  sim::Observation obs;
  const double R = 20.0, v = 8.0, w = v / R;
  // Neighbour 0 drives counter-clockwise on a circle of radius R about (0, R), ego frame.
  for (int t = 0; t < 11; ++t) {
    const double th = w * (t - 10) * 0.1;
    obs.neighbor(0, t, 0) = static_cast<float>(R * std::sin(th) + 5.0);
    obs.neighbor(0, t, 1) = static_cast<float>(R - R * std::cos(th));
    obs.neighbor(0, t, 2) = static_cast<float>(th);
    obs.neighbor(0, t, 3) = static_cast<float>(v * std::cos(th));
    obs.neighbor(0, t, 4) = static_cast<float>(v * std::sin(th));
  }
  sim::PlanBatch plans;
  plans.count = 3;
  predictor::CvtrPredictor cvtr;
  const sim::Prediction p = cvtr.predict(obs, plans);
  CHECK(p.valid[0]);
  CHECK_FALSE(p.valid[1]);
  for (int k = 0; k < 30; ++k) {
    const float* f = p.at(2, 0) + 3 * k;
    CHECK(std::hypot(f[0] - 5.0, f[1] - R) == doctest::Approx(R).epsilon(1e-4));
    CHECK(f[2] == doctest::Approx(w * (k + 1) * 0.1).epsilon(1e-4));
  }
}

TEST_CASE("the planner avoids a collision it predicts, and brakes when every candidate collides") {
  const sim::Scenario sc = road(2, 0.0, 0.0, 300.0);
  const sim::Pose2 start{{20.0, 0.0}, 0.0};
  const sim::EgoState ego{start, 10.0, 0.0, 0.0, 0.0};
  sim::Observation obs = observation_on(sc, start, {0, 1});
  // A standing car 15 m ahead in the ego's lane (as history: 11 identical states).
  for (int t = 0; t < 11; ++t) {
    obs.neighbor(0, t, 0) = 15.0f;
    obs.neighbor(0, t, 2) = 0.0f;
  }
  obs.neighbor_ids[0] = 7;
  predictor::CvtrPredictor cvtr;
  sim::Rng rng(1);
  planner::PlannerParams params;
  const planner::PlanResult r = planner::plan(obs, ego, sc, cvtr, params, rng);
  REQUIRE(r.chosen >= 0);
  CHECK(r.costs[static_cast<std::size_t>(r.chosen)].collision == 0.0);
  CHECK_FALSE(r.emergency);
  CHECK(r.costs.size() == r.candidates.size());
  // A wall of standing cars across both lanes right in front: only emergency braking is left.
  for (int i = 0; i < 2; ++i)
    for (int t = 0; t < 11; ++t) {
      obs.neighbor(i, t, 0) = 4.5f;
      obs.neighbor(i, t, 1) = 3.2f * static_cast<float>(i);
    }
  const planner::PlanResult wall = planner::plan(obs, ego, sc, cvtr, params, rng);
  CHECK(wall.emergency);
  CHECK(wall.candidates[static_cast<std::size_t>(wall.chosen)].emergency);
}

namespace {

// Predicts like CVTR but throws on its `fail_at`-th call: a bug inside one episode's planning.
class FailingPredictor : public sim::Predictor {
 public:
  explicit FailingPredictor(int fail_at) : fail_at_(fail_at) {}
  sim::Prediction predict(const sim::Observation& o, const sim::PlanBatch& p) override {
    if (++calls_ == fail_at_) throw std::runtime_error("predictor exploded");
    return cvtr_.predict(o, p);
  }
  std::string name() const override { return "failing"; }

 private:
  predictor::CvtrPredictor cvtr_;
  int fail_at_;
  int calls_ = 0;
};

}  // namespace

TEST_CASE("episode runner: same results for 1 and 2 workers; an exception names scenario and seed") {
  const auto sc = std::make_shared<const sim::Scenario>(sim::load_scenario(INTERPLAY_SOURCE_DIR "/scenarios/merge.yaml"));
  const std::vector<std::uint64_t> seeds = {3, 4, 5};
  planner::EpisodeDriver d;
  d.make_predictor = [] { return std::make_unique<predictor::CvtrPredictor>(); };
  planner::EpisodeRunOptions one, two;
  two.workers = 2;
  const auto a = planner::run_episodes(sc, seeds, {}, d, one);
  const auto b = planner::run_episodes(sc, seeds, {}, d, two);
  REQUIRE(a.size() == 3);
  for (std::size_t k = 0; k < a.size(); ++k) {
    CHECK(a[k].seed == seeds[k]);
    CHECK(a[k].log_hash == b[k].log_hash);
    CHECK(a[k].outcome != sim::EpisodeEvent::kNone);
    CHECK(!a[k].reason.empty());
  }
  // Every episode's predictor fails on its 3rd call (one predictor per worker, so with one worker
  // only the first episode fails: its predictor is then past call 3).
  d.make_predictor = [] { return std::make_unique<FailingPredictor>(3); };
  std::string message;
  try {
    planner::run_episodes(sc, {7, 8}, {}, d, one);
  } catch (const std::runtime_error& e) {
    message = e.what();
  }
  CHECK(message.find(sc->name + ", seed 7: predictor exploded") == 0);
  CHECK(message.find("more episodes failed") == std::string::npos);
  // A planner driver without a factory is a programming error, reported before any thread starts.
  d.make_predictor = nullptr;
  CHECK_THROWS_AS(planner::run_episodes(sc, seeds, {}, d, one), std::invalid_argument);
}

namespace {

// The closed loop by hand (drive_episode's schedule), so that a test can fork between steps.
struct ManualLoop {
  planner::ClosedLoopParams params;
  predictor::CvtrPredictor cvtr;
  sim::Rng rng{5};
  sim::Trajectory current;
  int since = 1 << 20;

  sim::Trajectory next(const sim::Episode& ep) {
    if (since >= params.replan_every || since >= static_cast<int>(current.points.size())) {
      const sim::Observation obs = sim::observe(ep.log(), ep.log().frames.size() - 1, ep.scenario());
      const planner::PlanResult r = planner::plan(obs, ep.world().ego_state(), ep.scenario(), cvtr, params.planner, rng);
      current = r.chosen >= 0 ? r.plan() : sim::Trajectory{};
      since = 0;
    }
    sim::Trajectory rest;
    if (since < static_cast<int>(current.points.size())) rest.points.assign(current.points.begin() + since, current.points.end());
    ++since;
    return rest;
  }
};

std::shared_ptr<const sim::Scenario> paper_scenario(const std::string& name) {
  return std::make_shared<const sim::Scenario>(sim::load_scenario(INTERPLAY_SOURCE_DIR "/scenarios/" + name + ".yaml"));
}

}  // namespace

TEST_CASE("a fork of the episode, stepped with the ego's plans, logs exactly what the original logs") {
  for (const char* name : {"intersection", "merge", "overtake"}) {
    const auto sc = paper_scenario(name);
    for (const std::uint64_t seed : {1ull, 12ull}) {
      CAPTURE(name);
      CAPTURE(seed);
      // The reference: the same episode never forked.
      sim::Episode plain(sc);
      plain.reset(seed);
      ManualLoop lp;
      while (!plain.done()) plain.step(lp.next(plain));
      // Forks at three instants (mid-replanning too), each stepped on alongside the original.
      for (const long at : {0L, 23L, 61L}) {
        CAPTURE(at);
        sim::Episode ep(sc);
        ep.reset(seed);
        ManualLoop la;
        for (long k = 0; k < at && !ep.done(); ++k) ep.step(la.next(ep));
        if (ep.done()) continue;
        sim::Episode fork = ep.fork();
        // A second fork driven elsewhere (braking) must not disturb either.
        sim::Episode other = ep.fork();
        for (int k = 0; k < 20 && !other.done(); ++k) other.step(sim::Trajectory{});
        while (!ep.done()) {
          const sim::Trajectory plan = la.next(ep);
          ep.step(plan);
          REQUIRE_FALSE(fork.done());
          fork.step(plan);
        }
        CHECK(fork.done());
        CHECK(fork.log().frames.size() == ep.log().frames.size());
        CHECK(sim::hash_log(fork.log()) == sim::hash_log(ep.log()));
        CHECK(sim::hash_log(ep.log()) == sim::hash_log(plain.log()));
        CHECK(fork.world().counters().traffic_collisions == ep.world().counters().traffic_collisions);
      }
    }
  }
}

TEST_CASE("the oracle: its future for the executed candidate is what happened up to the next replanning") {
  for (const char* name : {"intersection", "merge", "overtake"}) {
    const auto sc = paper_scenario(name);
    CAPTURE(name);
    sim::Episode ep(sc);
    ep.reset(3);
    predictor::OraclePredictor oracle;
    planner::ClosedLoopParams params;
    sim::Rng rng(9);
    struct Cycle {
      std::size_t frame;
      sim::Observation obs;
      sim::Prediction prediction;
      int chosen;
      bool collides;
    };
    std::vector<Cycle> cycles;
    planner::drive_episode(ep, oracle, params, rng, [&](const planner::PlanResult& r, const sim::Observation& o) {
      REQUIRE(oracle.rollouts().size() == r.candidates.size());
      cycles.push_back({ep.log().frames.size() - 1, o, r.prediction, r.chosen, oracle.rollouts()[static_cast<std::size_t>(r.chosen)].collides()});
    });
    REQUIRE(cycles.size() > 3);
    const auto& frames = ep.log().frames;
    long compared = 0;
    for (const Cycle& c : cycles) {
      for (int t = 0; t < params.replan_every && c.frame + 1 + static_cast<std::size_t>(t) < frames.size(); ++t) {
        const sim::EpisodeFrame& f = frames[c.frame + 1 + static_cast<std::size_t>(t)];
        for (int slot = 0; slot < sim::Prediction::kAgents; ++slot) {
          const sim::AgentId id = c.obs.neighbor_ids[static_cast<std::size_t>(slot)];
          if (id < 0) continue;
          CHECK(c.prediction.valid[static_cast<std::size_t>(slot)]);
          const auto it = std::find_if(f.agents.begin(), f.agents.end(), [&](const sim::AgentState& a) { return a.id == id; });
          if (it == f.agents.end()) continue;  // it left: the oracle extrapolates
          const float* p = c.prediction.at(c.chosen, slot) + 3 * t;
          const sim::Vec2 q = sim::to_ego_frame(c.obs.frame, it->pose.position);
          CHECK(p[0] == static_cast<float>(q.x));
          CHECK(p[1] == static_cast<float>(q.y));
          CHECK(p[2] == static_cast<float>(sim::wrap_angle(it->pose.heading_rad - c.obs.frame.heading_rad)));
          ++compared;
        }
      }
    }
    CHECK(compared > 50);
    // The ego's contact in the executed rollout is the episode's own collision, and only then.
    const Cycle& last = cycles.back();
    const bool ended_in_contact = ep.log().outcome == sim::EpisodeEvent::kCollision;
    if (frames.size() - 1 - last.frame <= static_cast<std::size_t>(params.replan_every)) CHECK(last.collides == ended_in_contact);
  }
}

TEST_CASE("the oracle refuses the SUMO world and a plan batch without exact trajectories") {
  const auto sc = paper_scenario("merge");
  sim::Episode ep(sc, {}, [] { return std::unique_ptr<sim::ExternalTraffic>(); });
  predictor::OraclePredictor oracle;
  CHECK_THROWS_AS(oracle.see_episode(ep), std::invalid_argument);
  sim::Observation obs;
  sim::PlanBatch plans;
  plans.count = 1;
  CHECK_THROWS_AS(oracle.predict(obs, plans), std::logic_error);
}
