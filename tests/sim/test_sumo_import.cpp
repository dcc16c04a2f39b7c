// GCC 12 warns falsely (-Wrestrict, its bug 105329) on the concatenations of string literals below.
#pragma GCC diagnostic ignored "-Wrestrict"

#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>

#include "interplay/sim/files.hpp"
#include "interplay/sim/lane_graph.hpp"
#include "interplay/sim/scenario.hpp"
#include "interplay/sim/sumo_import.hpp"
#include "xml_reader.hpp"

using namespace interplay::sim;
namespace fs = std::filesystem;

namespace {

const fs::path kNets = fs::path(INTERPLAY_SOURCE_DIR) / "tests" / "data" / "sumo-nets";

SumoImport import_file(const std::string& net, const std::string& from, const std::string& to, const std::string& routes = "") {
  SumoImportOptions o;
  o.net_file = (kNets / net).string();
  o.name = net;
  o.ego_from = from;
  o.ego_to = to;
  std::string r;
  if (!routes.empty()) {
    o.routes_file = (kNets / routes).string();
    r = read_file(o.routes_file);
  }
  return import_sumo(read_file(o.net_file), routes.empty() ? nullptr : &r, o);
}

SumoImport import_text(const std::string& net, const std::string& from = "a/0", const std::string& to = "a/0") {
  SumoImportOptions o;
  o.net_file = "x.net.xml";
  o.name = "x";
  o.ego_from = from;
  o.ego_to = to;
  return import_sumo(net, nullptr, o);
}

// The largest distance from points of lane `a` (every 0.25 m) to lane `b`'s centre line, over the
// part of `a` that `b` spans.
double deviation(const Lane& a, const Lane& b) {
  double worst = 0.0;
  for (double s = 0.0; s <= a.length_m(); s += 0.25) {
    const Vec2 p = a.centre.pose(s).position;
    const auto proj = b.centre.project(p);
    if (proj.s_m <= 1e-6 || proj.s_m >= b.length_m() - 1e-6) continue;  // beyond b's ends
    worst = std::max(worst, std::abs(proj.d_m));
  }
  return worst;
}

}  // namespace

TEST_CASE("import-sumo: export-sumo + netconvert + import-sumo gives the intersection's lane graph back") {
  const SumoImport x = import_file("intersection.net.xml", "from_south/0", "to_west/0");
  const Scenario got = parse_scenario(x.yaml, "imported.yaml");
  const Scenario want = load_scenario(fs::path(INTERPLAY_SOURCE_DIR) / "scenarios" / "intersection.yaml");
  CHECK(x.roads == 8);
  CHECK(x.junctions == 1);
  CHECK(x.connections == 14);
  REQUIRE(got.graph.lanes().size() == want.graph.lanes().size());
  CHECK(got.graph.conflicts().size() == want.graph.conflicts().size());
  double road_dev = 0.0, road_len = 0.0, conn_dev = 0.0;
  for (LaneId id = 0; id < static_cast<LaneId>(want.graph.lanes().size()); ++id) {
    const Lane& w = want.graph.lane(id);
    const auto gid = got.graph.find_lane(w.name);
    REQUIRE_MESSAGE(gid, w.name);
    const Lane& g = got.graph.lane(*gid);
    CHECK(g.width_m == doctest::Approx(w.width_m));
    CHECK(g.successors.size() == w.successors.size());
    CHECK(g.turn == w.turn);
    CHECK(g.rank == w.rank);
    if (w.is_connector()) {
      conn_dev = std::max({conn_dev, deviation(w, g), deviation(g, w)});
    } else {
      road_dev = std::max({road_dev, deviation(w, g), deviation(g, w)});
      road_len = std::max(road_len, std::abs(g.length_m() - w.length_m()));
      CHECK(g.speed_limit_mps == doctest::Approx(w.speed_limit_mps));
    }
  }
  MESSAGE("roads: " << road_dev << " m off, lengths " << road_len << " m; connectors " << conn_dev << " m");
  CHECK(road_dev < 0.01);
  CHECK(road_len < 0.02);
  CHECK(conn_dev < 0.25);  // SUMO's internal lanes (netconvert's shapes of 5 points) against interplay's Bezier curves
}

TEST_CASE("import-sumo: the merge and the overtake come back") {
  // netconvert trims the merge's roads by its junction radius (4 m) and joins them through
  // junctions of straight internal lanes; the import meets them half way and turns the
  // acceleration lane's junction back into a lane link: the same lane graph.
  const SumoImport m = import_file("merge.net.xml", "ramp/0", "main_down/2", "merge.rou.xml");
  const Scenario got = parse_scenario(m.yaml, "imported.yaml");
  const Scenario want = load_scenario(fs::path(INTERPLAY_SOURCE_DIR) / "scenarios" / "merge.yaml");
  CHECK(m.continuations == 3);  // main_up -> main_merge -> main_down, ramp -> accel
  CHECK(m.junctions == 0);
  CHECK(m.flows == 2);
  REQUIRE(got.graph.lanes().size() == want.graph.lanes().size());
  const auto names = [](const LaneGraph& g, const std::vector<LaneId>& ids) {
    std::vector<std::string> v;
    for (LaneId id : ids) v.push_back(g.lane(id).name);
    return v;
  };
  const auto name_of = [](const LaneGraph& g, LaneId id) { return id == kNoLane ? std::string("-") : g.lane(id).name; };
  for (const Lane& w : want.graph.lanes()) {
    const auto gid = got.graph.find_lane(w.name);
    REQUIRE_MESSAGE(gid, w.name);
    const Lane& g = got.graph.lane(*gid);
    // 2 cm: export-sumo samples the ramp's arcs every 2 m (chords 0.9 cm inside them), SUMO rounds to 1 cm.
    CHECK_MESSAGE(std::max(deviation(w, g), deviation(g, w)) < 0.02, w.name);
    CHECK_MESSAGE(g.length_m() == doctest::Approx(w.length_m()).epsilon(0.0005), w.name);
    CHECK(names(got.graph, g.successors) == names(want.graph, w.successors));
    CHECK(name_of(got.graph, g.left) == name_of(want.graph, w.left));
    CHECK(name_of(got.graph, g.right) == name_of(want.graph, w.right));
    CHECK(g.change_left_allowed == w.change_left_allowed);
    CHECK(g.width_m == doctest::Approx(w.width_m));
  }
  for (const FlowSpec& f : got.traffic.flows) CHECK(f.route.size() >= 3);
  CHECK(got.ego.route.size() == want.ego.route.size());

  const SumoImport o = import_file("overtake.net.xml", "road/0", "road/0");
  const Scenario go = parse_scenario(o.yaml, "imported.yaml");
  const Scenario wo = load_scenario(fs::path(INTERPLAY_SOURCE_DIR) / "scenarios" / "overtake.yaml");
  REQUIRE(go.graph.lanes().size() == wo.graph.lanes().size());
  for (const Lane& w : wo.graph.lanes()) {
    const Lane& g = go.graph.lane(*go.graph.find_lane(w.name));
    CHECK(deviation(w, g) < 0.01);
    CHECK(g.length_m() == doctest::Approx(w.length_m()).epsilon(1e-4));
  }
}

TEST_CASE("import-sumo: what it cannot import is one clear error naming the file, line and element") {
  const std::string head = "<?xml version=\"1.0\"?>\n<net version=\"1.9\">\n";
  const std::string edge =
      "  <edge id=\"a\" from=\"n1\" to=\"n2\"><lane id=\"a_0\" index=\"0\" speed=\"13.89\" width=\"3.2\" shape=\"0,0 100,0\"/></edge>\n";
  CHECK(import_text(head + edge + "</net>\n").roads == 1);
  CHECK_THROWS_WITH(import_text(head + edge + "  <junction id=\"n2\" type=\"traffic_light\"/>\n"
                                           "  <edge id=\"b\" from=\"n2\" to=\"n3\"><lane id=\"b_0\" index=\"0\" shape=\"110,0 200,0\"/></edge>\n"
                                           "  <edge id=\":n2_0\" function=\"internal\"><lane id=\":n2_0_0\" index=\"0\" shape=\"100,0 110,0\"/></edge>\n"
                                           "  <connection from=\"a\" to=\"b\" fromLane=\"0\" toLane=\"0\" via=\":n2_0_0\" state=\"O\"/>\n</net>\n"),
                    doctest::Contains("x.net.xml:4: junction \"n2\" is of type traffic_light: traffic lights are not modelled"));
  CHECK_THROWS_WITH(import_text(head + edge + "  <junction id=\"n2\" type=\"right_before_left\"/>\n"
                                           "  <edge id=\"b\" from=\"n2\" to=\"n3\"><lane id=\"b_0\" index=\"0\" shape=\"110,0 200,0\"/></edge>\n"
                                           "  <connection from=\"a\" to=\"b\" fromLane=\"0\" toLane=\"0\"/>\n</net>\n"),
                    doctest::Contains("junction \"n2\" is of type right_before_left"));
  CHECK_THROWS_WITH(import_text(head + "  <edge id=\"a\" from=\"n1\" to=\"n2\"><lane id=\"a_0\" index=\"0\" shape=\"0,0 nan,0\"/></edge>\n</net>\n"),
                    doctest::Contains("x.net.xml:3: <lane id=\"a_0\"> shape: \"nan,0\" is not a point"));
  CHECK_THROWS_WITH(import_text(head + "  <edge id=\"a\" from=\"n1\" to=\"n2\"><lane id=\"a_0\" index=\"0\" speed=\"fast\" shape=\"0,0 1,0\"/></edge>\n</net>\n"),
                    doctest::Contains("x.net.xml:3: <lane> speed=\"fast\": expected a number"));
  CHECK_THROWS_WITH(import_text(head + edge + "  <connection from=\"a\" to=\"zz\" fromLane=\"0\" toLane=\"0\"/>\n</net>\n"),
                    doctest::Contains("x.net.xml:4: <connection>: unknown edge \"zz\""));
  CHECK_THROWS_WITH(import_text(head + edge + "</net>\n", "a/0", ""), doctest::Contains("the scenario needs the ego's start and goal: give --ego-to LANE"));
  CHECK_THROWS_WITH(import_text(head + edge + "</net>\n", "", ""),
                    doctest::Contains("give --ego-from LANE and --ego-to LANE (road/lane or SUMO's EDGE_INDEX); lanes where routes begin: a/0"));
  CHECK_THROWS_WITH(import_text(head + edge + "</net>\n", "b/0", "a/0"), doctest::Contains("--ego-from b/0: no car lane of that name"));
  CHECK_THROWS_WITH(import_text("<routes/>"), doctest::Contains("expected a SUMO network (<net>), got <routes>"));
  CHECK_THROWS_WITH(import_text(head + "  <edge id=\"a\" from=\"n1\" to=\"n2\"><lane id=\"a_0\" index=\"0\" allow=\"pedestrian\" shape=\"0,0 1,0\"/></edge>\n</net>\n"),
                    doctest::Contains("no edge with a lane for passenger cars"));
  // The edge's lane 0 is a sidewalk: the road has the other lanes, renumbered.
  const SumoImport side = import_text(head + "  <edge id=\"a\" from=\"n1\" to=\"n2\"><lane id=\"a_0\" index=\"0\" allow=\"pedestrian\" width=\"2\" shape=\"0,-2.6 100,-2.6\"/>"
                                             "<lane id=\"a_1\" index=\"1\" shape=\"0,0 100,0\"/></edge>\n</net>\n",
                                      "a_1", "a/0");
  CHECK(side.yaml.find("lanes: 1") != std::string::npos);
  CHECK(side.notes.size() == 0);
}

TEST_CASE("xml reader: hostile and broken input is refused with its line") {
  CHECK(parse_xml("<a x=\"1 &amp; &#x41;\"><b/><!-- c --></a>", "f").children.size() == 1);
  CHECK(*parse_xml("<a x=\"1 &amp; &#x41;\"/>", "f").attr("x") == "1 & A");
  CHECK_THROWS_WITH(parse_xml("<!DOCTYPE a [<!ENTITY e \"x\">]><a/>", "f"), doctest::Contains("f:1: a document type declaration"));
  CHECK_THROWS_WITH(parse_xml("<a x=\"&e;\"/>", "f"), doctest::Contains("unknown entity &e;"));
  CHECK_THROWS_WITH(parse_xml("<a>\n<b>\n</a>", "f"), doctest::Contains("f:3: </a> closes <b> (line 2)"));
  CHECK_THROWS_WITH(parse_xml("<a x=\"1\" x=\"2\"/>", "f"), doctest::Contains("attribute x given twice"));
  CHECK_THROWS_WITH(parse_xml("<a x=\"1/>", "f"), doctest::Contains("unterminated attribute value"));
  CHECK_THROWS_WITH(parse_xml("<a/><b/>", "f"), doctest::Contains("expected the end of the file"));
  CHECK_THROWS_WITH(parse_xml("<a x=\"&#0;\"/>", "f"), doctest::Contains("to no character"));
  std::string deep;
  for (int i = 0; i < 100; ++i) deep += "<a>";
  CHECK_THROWS_WITH(parse_xml(deep, "f"), doctest::Contains("nested deeper than 64"));
  XmlLimits small;
  small.max_elements = 3;
  CHECK_THROWS_WITH(parse_xml("<a><b/><b/><b/></a>", "f", small), doctest::Contains("more than 3 elements"));
}

TEST_CASE("import-sumo: lanes that SUMO does not lay parallel to lane 0 are moved, with a note") {
  const std::string net =
      "<net>\n  <edge id=\"a\" from=\"n1\" to=\"n2\"><lane id=\"a_0\" index=\"0\" width=\"3.2\" shape=\"0,0 50,0 100,0\"/>"
      "<lane id=\"a_1\" index=\"1\" width=\"3.2\" shape=\"0,3.2 50,3.5 100,3.2\"/></edge>\n</net>\n";
  const SumoImport x = import_text(net);
  REQUIRE(x.notes.size() == 1);
  CHECK(x.notes[0] == "edge \"a\": lane 1 lies up to 0.3 m from where interplay's offset of lane 0 puts it (SUMO's lane shapes are not parallel there)");
  const std::string parallel =
      "<net>\n  <edge id=\"a\" from=\"n1\" to=\"n2\"><lane id=\"a_0\" index=\"0\" width=\"3.2\" shape=\"0,0 50,0 100,0\"/>"
      "<lane id=\"a_1\" index=\"1\" width=\"3.2\" shape=\"0,3.2 50,3.2 100,3.2\"/></edge>\n</net>\n";
  CHECK(import_text(parallel).notes.empty());
}
