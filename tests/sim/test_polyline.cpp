#include <doctest/doctest.h>

#include <cmath>

#include "lane_graph_builder.hpp"
#include "interplay/sim/polyline.hpp"
#include "test_util.hpp"

using namespace interplay::sim;
using interplay::test::TestRng;

namespace {
constexpr double kRoundTripTol_m = 1e-3;  // the bound for x,y -> s,d -> x,y
constexpr double kLengthTol_m = 1e-3;
constexpr double kHeadingTol_rad = 2e-3;

NetworkSpec one_road(std::vector<SegmentSpec> segments, int lanes = 1) {
  NetworkSpec n;
  RoadSpec r;
  r.id = "r";
  r.start = {10.0, -5.0};
  r.heading_rad = deg_to_rad(30.0);
  r.lane_widths_m.assign(static_cast<std::size_t>(lanes), 3.2);
  r.speed_limits_mps.assign(static_cast<std::size_t>(lanes), 13.89);
  r.segments = std::move(segments);
  n.roads.push_back(r);
  return n;
}

SegmentSpec straight(double l) { return {SegmentSpec::Kind::kStraight, l, 0, 0, {}}; }
SegmentSpec arc(double r, double deg) { return {SegmentSpec::Kind::kArc, 0, r, deg_to_rad(deg), {}}; }
}  // namespace

TEST_CASE("straight polyline: length, heading, position and projection") {
  const Polyline line({{0, 0}, {3, 4}, {6, 8}});
  CHECK(line.length_m() == doctest::Approx(10.0));
  CHECK(line.heading(2.0) == doctest::Approx(std::atan2(4.0, 3.0)));
  CHECK(line.curvature(5.0) == doctest::Approx(0.0));
  const Vec2 p = line.position(5.0, 1.0);
  CHECK(p.x == doctest::Approx(3.0 - 0.8));
  CHECK(p.y == doctest::Approx(4.0 + 0.6));
  const FrenetCoord f = line.project(p);
  CHECK(f.s_m == doctest::Approx(5.0));
  CHECK(f.d_m == doctest::Approx(1.0));
  // Beyond the ends the projection extends the end segments.
  const FrenetCoord past = line.project({9.0, 12.0});
  CHECK(past.s_m == doctest::Approx(15.0));
  CHECK(past.d_m == doctest::Approx(0.0).epsilon(1e-9));
}

TEST_CASE("polyline rejects degenerate input") {
  CHECK_THROWS_AS(Polyline({{0, 0}}), std::invalid_argument);
  CHECK_THROWS_AS(Polyline({{0, 0}, {0, 0}, {1, 0}}), std::invalid_argument);
}

TEST_CASE("straight lane: arc length and heading") {
  const LaneGraph g = build_lane_graph(one_road({straight(73.5)}, 2));
  for (const Lane& l : g.lanes()) {
    CHECK(l.length_m() == doctest::Approx(73.5).epsilon(1e-12));
    CHECK(l.centre.heading(30.0) == doctest::Approx(deg_to_rad(30.0)));
  }
  // Lane 1 lies one lane width to the left of lane 0.
  const LanePoint lp = g.project_on_lane(0, g.lane(1).centre.position(20.0));
  CHECK(lp.d_m == doctest::Approx(3.2));
  CHECK(lp.s_m == doctest::Approx(20.0));
}

TEST_CASE("arc lanes: length R*angle, heading h0 + s/R, curvature 1/R, for each lane's own radius") {
  for (double angle : {90.0, -60.0}) {
    const double radius = 40.0;
    const LaneGraph g = build_lane_graph(one_road({straight(10.0), arc(radius, angle), straight(5.0)}, 3));
    for (const Lane& l : g.lanes()) {
      const double offset = 3.2 * l.index_on_road;  // to the left of lane 0
      const double r_lane = angle > 0 ? radius - offset : radius + offset;
      const double arc_len = r_lane * deg_to_rad(std::abs(angle));
      CAPTURE(l.name);
      CAPTURE(angle);
      CHECK(l.length_m() == doctest::Approx(15.0 + arc_len).epsilon(kLengthTol_m / 100.0));
      CHECK(std::abs(l.length_m() - (15.0 + arc_len)) < kLengthTol_m);
      const double s = 10.0 + 0.5 * arc_len;
      const double expected_heading = deg_to_rad(30.0) + deg_to_rad(angle) * 0.5;
      CHECK(std::abs(wrap_angle(l.centre.heading(s) - expected_heading)) < kHeadingTol_rad);
      const double sign = angle > 0 ? 1.0 : -1.0;
      CHECK(l.centre.curvature(s) == doctest::Approx(sign / r_lane).epsilon(0.01));
      CHECK(l.centre.curvature(5.0) == doctest::Approx(0.0));
    }
  }
}

TEST_CASE("Frenet round trip on curved lanes: random points within the strip") {
  const LaneGraph g = build_lane_graph(one_road({arc(25.0, 120.0), arc(60.0, -90.0), straight(8.0)}, 2));
  TestRng rng(7);
  double worst = 0.0;
  for (int i = 0; i < 20000; ++i) {
    const Lane& l = g.lane(static_cast<LaneId>(rng.next() % g.lanes().size()));
    const double s = rng.uniform(0.0, l.length_m());
    const double d = rng.uniform(-0.5 * l.width_m, 0.5 * l.width_m);
    const Vec2 p = l.centre.position(s, d);
    const FrenetCoord f = l.centre.project(p);
    worst = std::max(worst, distance(l.centre.position(f.s_m, f.d_m), p));
    CHECK(std::abs(f.s_m - s) < 1e-6);
    CHECK(std::abs(f.d_m - d) < 1e-6);
  }
  CHECK(worst < kRoundTripTol_m);
}

TEST_CASE("projection is continuous across vertices (no gaps on the convex side)") {
  // A sharp corner: points on the outside of the vertex must still project (onto the vertex's fan).
  const Polyline line({{0, 0}, {10, 0}, {10, 10}});
  for (double a = -89.0; a <= -1.0; a += 4.0) {
    const Vec2 p = Vec2{10, 0} + unit_from_heading(deg_to_rad(a)) * 1.0;
    const FrenetCoord f = line.project(p);
    CHECK(distance(line.position(f.s_m, f.d_m), p) < 1e-9);
    CHECK(f.d_m < 0.0);
  }
}
