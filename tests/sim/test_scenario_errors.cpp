#include <filesystem>
#include <doctest/doctest.h>

#include <regex>

#include "interplay/sim/config_error.hpp"
#include "interplay/sim/scenario.hpp"

using namespace interplay::sim;

namespace {

// A small valid scenario; each case below breaks one thing in it.
const std::string kGood = R"(name: tiny
network:
  roads:
    - id: a
      start: {x: 0.0, y: 0.0}
      heading_deg: 0
      lanes: 2
      segments:
        - straight: 50
    - id: b
      start: {x: 70.0, y: 0.0}
      heading_deg: 0
      lanes: 1
      segments: [{straight: 50}]
  junctions:
    - id: j
      connections:
        - {from: a/0, to: b/0}
traffic:
  flows:
    - {id: f, from: a/0, to: b/0, rate_vph: [300, 600]}
ego:
  start: {x: 5.0, y: 0.0}
  goal: {x: 120.0, y: 0.0}
)";

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  REQUIRE_MESSAGE(pos != std::string::npos, "test setup: '" << from << "' not in the base scenario");
  text.replace(pos, from.size(), to);
  return text;
}

struct Expect {
  int line;
  std::string key;
  std::string message_part;
};

void check_error(const std::string& yaml, const Expect& e) {
  try {
    (void)parse_scenario(yaml, "bad.yaml");
    FAIL("expected a ConfigError for: " << e.message_part);
  } catch (const ConfigError& err) {
    const std::string what = err.what();
    CAPTURE(what);
    CHECK(err.where().file == "bad.yaml");
    CHECK(err.where().line == e.line);
    CHECK(err.where().key_path == e.key);
    CHECK(what.find(e.message_part) != std::string::npos);
    const std::string prefix = "bad.yaml:" + std::to_string(e.line) + ": " + (e.key.empty() ? "" : e.key + ": ");
    CHECK(what.rfind(prefix, 0) == 0);
    CHECK(what.find('\n') == std::string::npos);  // one line
  }
}

}  // namespace

TEST_CASE("the base scenario of the error tests is valid") {
  const Scenario sc = parse_scenario(kGood, "good.yaml");
  CHECK(sc.graph.lanes().size() == 4);
  CHECK(sc.ego.route.size() == 3);
}

TEST_CASE("unknown keys are errors, at top level and nested") {
  check_error(replace(kGood, "name: tiny", "name: tiny\ncolour: blue"), {2, "colour", "unknown key"});
  check_error(replace(kGood, "      lanes: 2", "      lanes: 2\n      lane_widht_m: 3.0"),
              {8, "network.roads[0].lane_widht_m", "unknown key: expected one of"});
  check_error(replace(kGood, "rate_vph: [300, 600]}", "rate_vph: [300, 600], driver: {idm: {v0: 3}}}"),
              {21, "traffic.flows[0].driver.idm.v0", "unknown key"});
}

TEST_CASE("missing keys name the key path") {
  check_error(replace(kGood, "      lanes: 2\n", ""), {4, "network.roads[0].lanes", "missing required key"});
  check_error(replace(kGood, "  goal: {x: 120.0, y: 0.0}\n", ""), {23, "ego.goal", "missing required key"});
}

TEST_CASE("wrong types") {
  check_error(replace(kGood, "lanes: 2", "lanes: two"), {7, "network.roads[0].lanes", "expected an integer"});
  check_error(replace(kGood, "heading_deg: 0\n      lanes: 2", "heading_deg: [0]\n      lanes: 2"),
              {6, "network.roads[0].heading_deg", "expected a number"});
  check_error(replace(kGood, "lanes: 2", "lanes: 2.5"), {7, "network.roads[0].lanes", "expected an integer"});
}

TEST_CASE("impossible values") {
  check_error(replace(kGood, "      lanes: 2\n", "      lanes: 2\n      lane_width_m: -3.2\n"),
              {8, "network.roads[0].lane_width_m", "expected a number in [1, 10], got -3.2"});
  check_error(replace(kGood, "straight: 50\n", "straight: 0\n"), {9, "network.roads[0].segments[0].straight",
                                                                  "expected a number in"});
  check_error(replace(kGood, "rate_vph: [300, 600]", "rate_vph: [600, 300]"),
              {21, "traffic.flows[0].rate_vph", "lo <= hi"});
  check_error(replace(kGood, "segments:\n        - straight: 50", "segments:\n        - arc: {radius_m: 2, angle_deg: 90}"),
              {9, "network.roads[0].segments[0]", "too tight"});
}

TEST_CASE("a connector to a lane that does not exist, or from an unknown road") {
  check_error(replace(kGood, "{from: a/0, to: b/0}", "{from: a/0, to: b/3}"),
              {18, "network.junctions[0].connections[0]", "lane \"b/3\" does not exist: road \"b\" has lanes 0..0"});
  check_error(replace(kGood, "{from: a/0, to: b/0}", "{from: z/0, to: b/0}"),
              {18, "network.junctions[0].connections[0]", "unknown road \"z\""});
}

TEST_CASE("a goal or start off every lane") {
  check_error(replace(kGood, "goal: {x: 120.0, y: 0.0}", "goal: {x: 120.0, y: 30.0}"),
              {24, "ego.goal", "is off every lane"});
  check_error(replace(kGood, "start: {x: 5.0, y: 0.0}", "start: {x: 60.0, y: 0.0}"),
              {23, "ego.start", "inside a junction"});
}

TEST_CASE("roads that do not meet, unreachable routes, bad distributions") {
  check_error(replace(kGood, "      lanes: 1\n", "      lanes: 1\n      next: a\n"),
              {14, "network.roads[1].next", "expected equal lane counts"});
  check_error(replace(kGood, "from: a/0, to: b/0, rate", "from: b/0, to: a/0, rate"), {21, "traffic.flows[0].to", "cannot be reached"});
  check_error(replace(kGood, "rate_vph: [300, 600]}", "rate_vph: 300, driver: {idm: {max_accel_mps2: {poisson: 3}}}}"),
              {21, "traffic.flows[0].driver.idm.max_accel_mps2", "unknown distribution \"poisson\""});
}

TEST_CASE("semantic checks: goals behind or at the start, roads crossing or on top of each other, size limits") {
  // Lanes are one-way: a goal behind the start is never reached.
  check_error(replace(kGood, "start: {x: 5.0, y: 0.0}\n  goal: {x: 120.0, y: 0.0}", "start: {x: 30.0, y: 0.0}\n  goal: {x: 10.0, y: 0.0}"),
              {24, "ego.goal", "lies 20 m behind the start along the one-way lanes"});
  check_error(replace(kGood, "goal: {x: 120.0, y: 0.0}", "goal: {x: 6.5, y: 0.0}"), {24, "ego.goal", "is within goal_radius_m = 2 m of the start"});
  // A road straight across another, without a junction.
  const std::string crossing = "    - {id: c, start: {x: 25.0, y: -30.0}, heading_deg: 90, lanes: 1, segments: [{straight: 60}]}\n  junctions:";
  check_error(replace(kGood, "  junctions:", crossing), {4, "network.roads[0]", "road \"a\" crosses road \"c\" at (25.0, 0.0) without a junction"});
  // A copy of road a, on top of it.
  const std::string twin = "    - {id: c, start: {x: 0.0, y: 0.0}, heading_deg: 0, lanes: 1, segments: [{straight: 50}]}\n  junctions:";
  check_error(replace(kGood, "  junctions:", twin), {4, "network.roads[0]", "road \"a\" lies on top of road \"c\""});
  // A road that loops back across itself (here through one of its own vertices).
  check_error(replace(kGood, "        - straight: 50\n", "        - straight: 50\n        - arc: {radius_m: 10, angle_deg: 270}\n        - straight: 30\n"),
              {4, "network.roads[0]", "road \"a\" crosses itself"});
  // Roads joined end to end, side by side and through junctions are fine: the paper's scenarios.
  for (const char* name : {"intersection", "merge", "overtake"})
    CHECK_NOTHROW(load_scenario(std::filesystem::path(INTERPLAY_SOURCE_DIR) / "scenarios" / (std::string(name) + ".yaml")));
  // Size limits: the message names the limit instead of an allocation failure.
  std::string many = "name: big\nnetwork:\n  roads:\n";
  for (int i = 0; i < 30; ++i)
    many += "    - {id: r" + std::to_string(i) + ", start: {x: 0, y: " + std::to_string(60 * i) +
            "}, heading_deg: 0, lanes: 16, segments: [{straight: 99999}]}\n";
  many += "ego: {start: {x: 10, y: 0}, goal: {x: 90, y: 0}}\n";
  check_error(many, {10, "network.roads[6]", "centre-line vertices (interplay's network size limit)"});
  check_error("name: far\nnetwork:\n  roads:\n    - {id: a, start: {x: 0, y: 0}, heading_deg: 0, lanes: 1, segments: [{straight: 100}]}\n"
              "    - {id: b, start: {x: 0, y: 30000}, heading_deg: 0, lanes: 1, segments: [{straight: 100}]}\n"
              "ego: {start: {x: 10, y: 0}, goal: {x: 90, y: 0}}\n",
              {3, "network", "at most 20000 m per side (interplay's network size limit)"});
}

TEST_CASE("YAML syntax errors and empty files") {
  check_error(replace(kGood, "lanes: 2", "lanes: [2"), {8, "", "YAML syntax error"});
  try {
    (void)parse_scenario("", "empty.yaml");
    FAIL("expected an error");
  } catch (const ConfigError& e) {
    CHECK(std::string(e.what()).find("empty.yaml:1: the file is empty") == 0);
  }
}

TEST_CASE("text that is not UTF-8 is refused at its line; UTF-8 names are kept") {
  check_error(replace(kGood, "name: tiny", "name: caf\xe9"), {1, "", "not UTF-8 text: byte 0xE9 at column 10"});
  check_error(replace(kGood, "name: tiny", "name: tiny\n# \xc0\xaf overlong"), {2, "", "not UTF-8 text: byte 0xC0 at column 3"});
  check_error(replace(kGood, "name: tiny", "name: tiny\n# \xed\xa0\x80 a surrogate"), {2, "", "not UTF-8 text: byte 0xED"});
  check_error(replace(kGood, "name: tiny", "name: t\xf0\x9f"), {1, "", "not UTF-8 text: byte 0xF0 at column 8"});
  CHECK(parse_scenario(replace(kGood, "name: tiny", "name: caf\xc3\xa9 \xf0\x9f\x9a\x97"), "ok.yaml").name == "caf\xc3\xa9 \xf0\x9f\x9a\x97");
}

TEST_CASE("a file that cannot be opened") {
  CHECK_THROWS_WITH_AS(load_scenario("/nonexistent/x.yaml"), doctest::Contains("/nonexistent/x.yaml: cannot open"),
                       ConfigError);
}

TEST_CASE("overrides reach the parameter structs; defaults stay elsewhere") {
  const Scenario sc = parse_scenario(
      replace(kGood, "traffic:\n", "simulation: {episode_steps: 300}\ntraffic:\n  driver: {idm: {time_headway_s: 1.5}}\n"),
      "o.yaml");
  CHECK(sc.simulation.episode_steps == 300);
  CHECK(sc.simulation.step_s == doctest::Approx(0.1));
  CHECK(sc.traffic.driver.idm.time_headway_s.a == doctest::Approx(1.5));
  CHECK(sc.traffic.flows[0].driver.idm.time_headway_s.a == doctest::Approx(1.5));  // flows inherit
  CHECK(sc.traffic.driver.idm.max_accel_mps2.a == doctest::Approx(2.6));
  const std::string dump = dump_parameters(sc);
  CHECK(dump.find("episode_steps: 300") != std::string::npos);
  CHECK(dump.find("time_headway_s: 1.5") != std::string::npos);
}

TEST_CASE("fuzzer findings (tests/sim/regressions/): each is refused with a ConfigError, nothing else") {
  const std::filesystem::path dir = std::filesystem::path(INTERPLAY_SOURCE_DIR) / "tests" / "sim" / "regressions";
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    ++files;
    CAPTURE(entry.path().string());
    CHECK_THROWS_AS(interplay::sim::load_scenario(entry.path()), interplay::sim::ConfigError);
  }
  CHECK(files > 0);
}

TEST_CASE("polyline segments and connection shapes (what import-sumo writes)") {
  // Road a as a polyline with a 10 deg corner: lane 1 stays parallel to both legs (mitred).
  const std::string poly = replace(kGood, "        - straight: 50", "        - polyline: [[25, 0], [49.620, 4.341]]");
  const Scenario sc = parse_scenario(replace(poly, "{from: a/0, to: b/0}", "{from: a/0, to: b/0, shape: [[49.62, 4.341], [60, 2], [70, 0]]}"), "p.yaml");
  const Lane& l1 = sc.graph.lane(*sc.graph.find_lane("a/1"));
  CHECK(l1.centre.project({10.0, 3.2}).d_m == doctest::Approx(0.0).epsilon(1e-9));
  const double h = std::atan2(4.341, 24.620);  // the second leg's heading
  const Vec2 on_leg{25.0 + 15.0 * std::cos(h) - 3.2 * std::sin(h), 15.0 * std::sin(h) + 3.2 * std::cos(h)};
  CHECK(std::abs(l1.centre.project(on_leg).d_m) < 1e-9);
  const Lane& c = sc.graph.lane(*sc.graph.find_lane("j:a/0>b/0"));
  CHECK(c.centre.project({60.0, 2.0}).d_m == doctest::Approx(0.0).epsilon(1e-9));
  check_error(replace(kGood, "        - straight: 50", "        - polyline: [[25, 0], [25, 0.0001]]"),
              {9, "network.roads[0].segments[0]", "polyline point 1 (25, 0.0001) is within 1 mm of the point before it"});
  check_error(replace(kGood, "        - straight: 50", "        - polyline: [[25, 5]]"),
              {9, "network.roads[0].segments[0]", "the road's heading_deg is 0.000 but its polyline's first leg heads 11.310 deg"});
  check_error(replace(kGood, "        - straight: 50", "        - polyline: [[25, 0], [20, 3]]"),
              {9, "network.roads[0].segments[0]", "turns the line by 149.0 deg at the vertex before it: expected at most 90 deg"});
  check_error(replace(kGood, "        - straight: 50", "        - polyline: [[25, 0, 1]]"),
              {9, "network.roads[0].segments[0].polyline[0]", "expected a point [x, y], got a list of 3"});
  check_error(replace(kGood, "        - straight: 50", "        - polyline: []"),
              {9, "network.roads[0].segments[0].polyline", "expected 1 to 100000 points [x, y], got 0"});
  check_error(replace(kGood, "{from: a/0, to: b/0}", "{from: a/0, to: b/0, shape: [[50, 1], [70, 0]]}"),
              {18, "network.junctions[0].connections[0]", "the connection's shape starts at (50.000, 1.000), 1.000 m from the end of \"a/0\""});
}
