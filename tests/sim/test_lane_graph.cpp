#include <doctest/doctest.h>

#include <algorithm>
#include <set>

#include "interplay/sim/scenario.hpp"
#include "test_util.hpp"

using namespace interplay::sim;
using interplay::test::load;
using interplay::test::TestRng;

namespace {
constexpr double kRoundTripTol_m = 1e-3;
const char* const kScenarios[] = {"intersection", "merge", "overtake"};

LaneId lane_named(const LaneGraph& g, const std::string& name) {
  const auto id = g.find_lane(name);
  REQUIRE_MESSAGE(id.has_value(), "no lane " << name);
  return *id;
}

LaneId connector(const LaneGraph& g, const std::string& from, const std::string& to) {
  return lane_named(g, "centre:" + from + ">" + to);
}

// The reference answer for project(): every lane, every segment, no index.
std::optional<LanePoint> brute_force(const LaneGraph& g, Vec2 p) {
  std::optional<LanePoint> best;
  for (const Lane& l : g.lanes())
    for (std::size_t i = 0; i < l.centre.segment_count(); ++i) {
      // Same rule as the index: the end segments extend past dead ends by up to half a width.
      const bool dead_end = (i == 0 && l.predecessors.empty()) || (i + 1 == l.centre.segment_count() && l.successors.empty());
      const auto f = l.centre.project_on_segment(i, p, dead_end);
      if (!f || std::abs(f->d_m) > 0.5 * l.width_m) continue;
      if (std::max(-f->s_m, f->s_m - l.length_m()) > 0.5 * l.width_m) continue;
      if (!best || std::abs(f->d_m) / (0.5 * l.width_m) < std::abs(best->d_m) / (0.5 * g.lane(best->lane).width_m))
        best = LanePoint{l.id, f->s_m, f->d_m, true};
    }
  return best;
}
}  // namespace

TEST_CASE("Frenet round trips over random points of every scenario (x,y -> lane,s,d -> x,y within 1 mm)") {
  for (const char* name : kScenarios) {
    const Scenario sc = load(name);
    const LaneGraph& g = sc.graph;
    TestRng rng(42);
    int checked = 0;
    double worst = 0.0;
    for (int i = 0; i < 20000; ++i) {
      const Lane& l = g.lane(static_cast<LaneId>(rng.next() % g.lanes().size()));
      const Vec2 p = l.centre.position(rng.uniform(0.0, l.length_m()), rng.uniform(-0.49, 0.49) * l.width_m);
      const auto lp = g.project(p);
      REQUIRE(lp.has_value());
      CHECK(lp->inside);
      worst = std::max(worst, distance(g.pose_at(lp->lane, lp->s_m, lp->d_m).position, p));
      // The same through the lane the point was made on.
      const LanePoint own = g.project_on_lane(l.id, p);
      worst = std::max(worst, distance(g.pose_at(l.id, own.s_m, own.d_m).position, p));
      ++checked;
    }
    CAPTURE(name);
    CHECK(checked == 20000);
    CHECK(worst < kRoundTripTol_m);
  }
}

TEST_CASE("the spatial index finds what a scan over all lanes finds") {
  for (const char* name : kScenarios) {
    const Scenario sc = load(name);
    const Aabb b = sc.graph.bounds();
    TestRng rng(3);
    int hits = 0;
    for (int i = 0; i < 5000; ++i) {
      const Vec2 p{rng.uniform(b.min.x, b.max.x), rng.uniform(b.min.y, b.max.y)};
      const auto fast = sc.graph.project(p, std::nullopt, 0.0, 0.0);
      const auto slow = brute_force(sc.graph, p);
      CAPTURE(name);
      CAPTURE(p.x);
      CAPTURE(p.y);
      REQUIRE(fast.has_value() == slow.has_value());
      if (!slow) continue;
      ++hits;
      CHECK(std::abs(fast->d_m) / sc.graph.lane(fast->lane).width_m ==
            doctest::Approx(std::abs(slow->d_m) / sc.graph.lane(slow->lane).width_m));
      const Lane& fl = sc.graph.lane(fast->lane);
      if (fast->s_m >= 0.0 && fast->s_m <= fl.length_m()) CHECK(sc.graph.on_road(p, 0.0));
    }
    CHECK(hits > 100);
  }
}

TEST_CASE("projection near lane ends and inside the junction") {
  const Scenario sc = load("intersection");
  const LaneGraph& g = sc.graph;
  const LaneId approach = lane_named(g, "from_south/0");
  // 0.3 m before the stop line: the approach lane.
  auto lp = g.project({1.6, 89.3}, deg_to_rad(90));
  REQUIRE(lp);
  CHECK(lp->lane == approach);
  CHECK(lp->s_m == doctest::Approx(29.3));
  // 0.3 m past it, heading north: a connector from that lane, s about 0.3.
  lp = g.project({1.6, 89.9}, deg_to_rad(90));
  REQUIRE(lp);
  CHECK(g.lane(lp->lane).is_connector());
  CHECK(g.lane(lp->lane).predecessors.front() == approach);
  CHECK(lp->s_m == doctest::Approx(0.3).epsilon(0.05));
  // In the box, a heading picks the movement: heading west near the left turn's end.
  const LaneId left = connector(g, "from_south/0", "to_west/1");
  const Pose2 on_left = g.pose_at(left, 14.0, 0.2);
  lp = g.project(on_left.position, on_left.heading_rad);
  REQUIRE(lp);
  CHECK(lp->inside);
  CHECK(std::abs(wrap_angle(g.lane(lp->lane).centre.heading(lp->s_m) - on_left.heading_rad)) < deg_to_rad(30));
  // Just past a dead end (the goal lane's end) the lane still answers, with s beyond its length.
  const LaneId goal = lane_named(g, "to_west/0");
  lp = g.project({-50.4, 104.8}, deg_to_rad(180));
  REQUIRE(lp);
  CHECK(lp->lane == goal);
  CHECK(lp->s_m == doctest::Approx(43.2));
  // Off the road: the grass in a corner of the junction.
  CHECK_FALSE(g.on_road({20.0, 120.0}, 0.1));
  CHECK_FALSE(g.project({20.0, 120.0}, std::nullopt, 0.0, 5.0).has_value());
  // Off-road margin: 0.05 m outside the westbound road's north edge is on the road with +0.1 m.
  CHECK(g.on_road({20.0, 106.45}, 0.1));
  CHECK_FALSE(g.on_road({20.0, 106.45}, 0.0));
}

TEST_CASE("connectivity: each scenario's start lane reaches its goal lane, and every flow its exit") {
  for (const char* name : kScenarios) {
    const Scenario sc = load(name);
    CAPTURE(name);
    const auto route = sc.graph.shortest_route(sc.ego.start_lane, sc.ego.goal_lane);
    REQUIRE_FALSE(route.empty());
    CHECK(route.front() == sc.ego.start_lane);
    CHECK(route.back() == sc.ego.goal_lane);
    // Consecutive lanes are successors or permitted lane changes.
    for (std::size_t i = 0; i + 1 < route.size(); ++i) {
      const Lane& l = sc.graph.lane(route[i]);
      const bool succ = std::count(l.successors.begin(), l.successors.end(), route[i + 1]) > 0;
      const bool change = (l.left == route[i + 1] && l.change_left_allowed) ||
                          (l.right == route[i + 1] && l.change_right_allowed);
      CHECK((succ || change));
    }
    for (const FlowSpec& f : sc.traffic.flows) CHECK_FALSE(f.route.empty());
  }
}

TEST_CASE("ego route lengths match SCENARIOS.md") {
  struct Case {
    const char* name;
    double length_m;
  };
  for (const Case c : {Case{"intersection", 84.0}, Case{"merge", 191.0}, Case{"overtake", 190.0}}) {
    const Scenario sc = load(c.name);
    const auto& g = sc.graph;
    const double d = g.route_distance_m(sc.ego.route, g.project_on_lane(sc.ego.start_lane, sc.ego.start.position),
                                        g.project_on_lane(sc.ego.goal_lane, sc.ego.goal));
    CAPTURE(c.name);
    CHECK(d == doctest::Approx(c.length_m).epsilon(0.01));
  }
}

TEST_CASE("intersection geometry: connector lengths and speed limits from SCENARIOS.md") {
  const Scenario sc = load("intersection");
  const LaneGraph& g = sc.graph;
  const Lane& left = g.lane(connector(g, "from_south/0", "to_west/1"));
  const Lane& right = g.lane(connector(g, "from_south/0", "to_east/0"));
  const Lane& straight = g.lane(connector(g, "from_south/0", "to_north/0"));
  CHECK(left.turn == Turn::kLeft);
  CHECK(right.turn == Turn::kRight);
  CHECK(straight.turn == Turn::kStraight);
  CHECK(left.length_m() == doctest::Approx(16.9).epsilon(0.01));
  CHECK(right.length_m() == doctest::Approx(9.0).epsilon(0.015));
  CHECK(straight.length_m() == doctest::Approx(20.8));
  CHECK(left.speed_limit_mps == doctest::Approx(8.67));
  CHECK(right.speed_limit_mps == doctest::Approx(6.51));
  CHECK(straight.speed_limit_mps == doctest::Approx(13.89));
  // Connectors leave and join their lanes tangentially.
  constexpr double kTangentTol_rad = 1e-9;  // the frame takes the lanes' headings at the ends
  CHECK(std::abs(wrap_angle(left.centre.heading(0) - deg_to_rad(90))) < kTangentTol_rad);
  CHECK(std::abs(wrap_angle(left.centre.heading(left.length_m()) - deg_to_rad(180))) < kTangentTol_rad);
  CHECK(distance(left.centre.position(left.length_m()), Vec2{-7.2, 101.6}) < 1e-9);
}

TEST_CASE("intersection conflicts: the ego's left turn conflicts with exactly the movements SCENARIOS.md lists") {
  const Scenario sc = load("intersection");
  const LaneGraph& g = sc.graph;
  const LaneId ego_left = connector(g, "from_south/0", "to_west/1");
  const std::set<LaneId> expected{
      connector(g, "from_north/0", "to_south/0"),  // oncoming southbound straight
      connector(g, "from_east/0", "to_west/0"),    // westbound straight, outer
      connector(g, "from_east/1", "to_west/1"),    // westbound straight, inner
      connector(g, "from_east/1", "to_south/0"),   // westbound left
      connector(g, "from_west/0", "to_east/0"),    // eastbound straight, outer
      connector(g, "from_west/1", "to_east/1"),    // eastbound straight, inner
      connector(g, "from_west/1", "to_north/0"),   // eastbound left
  };
  std::set<LaneId> found;
  for (int k : g.conflicts_of(ego_left)) {
    const Conflict& c = g.conflicts()[static_cast<std::size_t>(k)];
    const LaneId other = c.lane_a == ego_left ? c.lane_b : c.lane_a;
    found.insert(other);
    // The ego yields to every one of them.
    CHECK(c.priority == other);
    // The zone lies inside both lanes.
    const double b0 = c.lane_a == ego_left ? c.a_begin_m : c.b_begin_m;
    const double b1 = c.lane_a == ego_left ? c.a_end_m : c.b_end_m;
    CHECK(b0 <= b1);
    CHECK(b1 <= g.lane(ego_left).length_m() + 1e-9);
  }
  CHECK(found == expected);
  // Spot checks of kinds and priorities elsewhere: a major straight beats a major left turn.
  const LaneId wb_inner = connector(g, "from_east/1", "to_west/1");
  const LaneId eb_left = connector(g, "from_west/1", "to_north/0");
  for (int k : g.conflicts_of(eb_left)) {
    const Conflict& c = g.conflicts()[static_cast<std::size_t>(k)];
    if (c.lane_a == wb_inner || c.lane_b == wb_inner) {
      CHECK(c.kind == Conflict::Kind::kCrossing);
      CHECK(c.priority == wb_inner);
    }
  }
  // Merging into one lane is a merge conflict.
  const LaneId ego_right_foe = connector(g, "from_east/0", "to_north/0");
  bool merge_found = false;
  for (int k : g.conflicts_of(ego_right_foe)) {
    const Conflict& c = g.conflicts()[static_cast<std::size_t>(k)];
    if (c.lane_a == eb_left || c.lane_b == eb_left) merge_found = c.kind == Conflict::Kind::kMerging;
  }
  CHECK(merge_found);
}

TEST_CASE("merge network: the acceleration lane runs beside lane 0 with a lane-change link") {
  const Scenario sc = load("merge");
  const LaneGraph& g = sc.graph;
  const Lane& accel = g.lane(lane_named(g, "accel/0"));
  const Lane& main0 = g.lane(lane_named(g, "main_merge/0"));
  CHECK(accel.left == main0.id);
  CHECK(main0.right == accel.id);
  CHECK(accel.change_left_allowed);
  CHECK(accel.successors.empty());  // it ends: cars must change lanes
  const Lane& ramp = g.lane(lane_named(g, "ramp/0"));
  CHECK(ramp.length_m() == doctest::Approx(59.75).epsilon(1e-3));
  CHECK(ramp.width_m == doctest::Approx(4.0));
  CHECK(distance(ramp.centre.position(ramp.length_m()), Vec2{96.0, 93.51}) < 0.01);
  CHECK(distance(sc.ego.start.position, ramp.centre.position(10.0)) < 0.1);
  CHECK(rad_to_deg(sc.ego.start.heading_rad) == doctest::Approx(23.0).epsilon(0.05));
}

TEST_CASE("local map: 3 paths x 51 waypoints 1 m apart, right to left, speed limits, padding") {
  const Scenario sc = load("overtake");
  const LaneGraph& g = sc.graph;
  // Middle lane of the 3-lane road, heading east.
  LocalMap m = g.local_map({{50.0, 100.0}, 0.0});
  for (int k = 0; k < LocalMap::kPaths; ++k) {
    CHECK(m.valid[static_cast<std::size_t>(k)] == LocalMap::kWaypoints);
    const auto& path = m.paths[static_cast<std::size_t>(k)];
    CHECK(path[0].position.x == doctest::Approx(50.0));
    CHECK(path[0].position.y == doctest::Approx(96.8 + 3.2 * k));
    for (int i = 1; i < LocalMap::kWaypoints; ++i)
      CHECK(distance(path[static_cast<std::size_t>(i)].position, path[static_cast<std::size_t>(i - 1)].position) ==
            doctest::Approx(1.0));
    CHECK(path[50].speed_limit_mps == doctest::Approx(13.89));
  }
  // Near the road's end the paths stop and the rest is zero padding (the predictor's mask).
  m = g.local_map({{180.0, 96.8}, 0.0});
  CHECK(m.valid[0] == 21);
  CHECK(m.paths[0][21].speed_limit_mps == 0.0);
  CHECK(m.paths[0][21].position.x == 0.0);

  // Through a junction the path follows the route, and one-lane roads leave slots 1 and 2 empty.
  const Scenario is = load("intersection");
  m = is.graph.local_map({{1.6, 80.0}, deg_to_rad(90)}, &is.ego.route);
  CHECK(m.valid[0] == LocalMap::kWaypoints);
  CHECK(m.valid[1] == 0);
  CHECK(m.valid[2] == 0);
  const MapWaypoint& last = m.paths[0][50];
  CHECK(last.position.x < 0.0);  // it turned left, on the route
  CHECK(last.speed_limit_mps == doctest::Approx(13.89));
  CHECK(m.paths[0][15].speed_limit_mps == doctest::Approx(8.67));  // on the left-turn connector
  // Off every lane: nothing.
  m = is.graph.local_map({{30.0, 130.0}, 0.0});
  CHECK(m.valid[0] == 0);
}
