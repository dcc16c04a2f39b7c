#include <fstream>
#include <set>
#include <sstream>

#include "interplay/sim/files.hpp"
#include "lane_graph_builder.hpp"
#include "interplay/sim/scenario.hpp"
#include "yaml_reader.hpp"
#include "config_yaml.hpp"

namespace interplay::sim {

std::string Distribution::describe() const {
  std::ostringstream o;
  switch (kind) {
    case Kind::kConstant: o << a; break;
    case Kind::kUniform: o << "U(" << a << ", " << b << ")"; break;
    case Kind::kNormal: o << "N(" << a << ", " << b << ") in [" << min << ", " << max << "]"; break;
  }
  return o.str();
}

namespace {

constexpr double kCoordLimit_m = 1e6;

// A parameter section of the file: every key optional (absent keys keep their defaults), every
// problem in it reported at once.
template <class S>
void read_overrides(const YamlReader& parent, const char* key, S& params) {
  if (const auto c = parent.optional_child(key)) load_schema(describe(params), *c);
}

std::string indented(const std::string& text, int depth) {
  std::string out, pad(static_cast<std::size_t>(2 * depth), ' ');
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out += pad + line + "\n";
  return out;
}

std::vector<double> per_lane(const YamlReader& road, const char* scalar_key, const char* list_key, int lanes,
                             double fallback, double lo, double hi) {
  if (road.has(scalar_key) && road.has(list_key))
    road.fail(list_key, std::string("give either ") + scalar_key + " or " + list_key + ", not both");
  if (road.has(list_key)) {
    const auto it = road.list(list_key);
    if (static_cast<int>(it.size()) != lanes)
      road.fail(list_key, "expected " + std::to_string(lanes) + " values (one per lane), got " + std::to_string(it.size()));
    std::vector<double> v;
    for (const auto& x : it) v.push_back(x.as_number(lo, hi));
    return v;
  }
  road.optional_child(list_key);
  return std::vector<double>(static_cast<std::size_t>(lanes), road.number(scalar_key, lo, hi, fallback));
}

// A list of [x, y] pairs (a polyline's vertices, a connector's shape).
std::vector<Vec2> read_points(const YamlReader& list, std::size_t min_points) {
  std::vector<Vec2> pts;
  const auto items = list.items();
  if (items.size() < min_points || items.size() > 100000)
    list.fail("expected " + std::to_string(min_points) + " to 100000 points [x, y], got " + std::to_string(items.size()));
  pts.reserve(items.size());
  for (const YamlReader& it : items) {
    const auto xy = it.items();
    if (xy.size() != 2) it.fail("expected a point [x, y], got a list of " + std::to_string(xy.size()));
    pts.push_back({xy[0].as_number(-kCoordLimit_m, kCoordLimit_m), xy[1].as_number(-kCoordLimit_m, kCoordLimit_m)});
  }
  return pts;
}

SegmentSpec read_segment(const YamlReader& r) {
  r.expect_map();
  SegmentSpec seg;
  seg.where = r.where();
  if (r.keys().size() != 1) r.fail("expected one of {straight: LENGTH_M}, {arc: {radius_m, angle_deg}} or {polyline: [[x, y], ...]}");
  if (r.has("straight")) {
    seg.kind = SegmentSpec::Kind::kStraight;
    seg.length_m = r.number("straight", 0.01, 1e5);
  } else if (r.has("arc")) {
    const YamlReader a = r.child("arc");
    a.expect_map();
    seg.kind = SegmentSpec::Kind::kArc;
    seg.radius_m = a.number("radius_m", 0.5, 1e5);
    const double deg = a.number("angle_deg", -359.0, 359.0);
    if (deg == 0.0) a.fail("angle_deg", "expected a non-zero heading change (> 0 turns left)");
    seg.angle_rad = deg_to_rad(deg);
    a.finish();
  } else if (r.has("polyline")) {
    seg.kind = SegmentSpec::Kind::kPolyline;
    seg.points = read_points(r.child("polyline"), 1);
  } else {
    r.fail("unknown segment type \"" + r.keys().front() + "\": expected straight, arc or polyline");
  }
  r.finish();
  return seg;
}

NetworkSpec read_network(const YamlReader& r) {
  r.expect_map();
  NetworkSpec net;
  net.where = r.where();
  const double default_width = r.number("lane_width_m", 1.0, 10.0, 3.2);
  const double default_limit = r.number("speed_limit_mps", 0.5, 70.0, 13.89);
  net.sample_spacing_m = r.number("sample_spacing_m", 0.05, 5.0, net.sample_spacing_m);
  for (const YamlReader& rr : r.list("roads")) {
    rr.expect_map();
    RoadSpec road;
    road.where = rr.where();
    road.id = rr.string("id");
    if (road.id.find_first_of("/:>") != std::string::npos) rr.fail("id", "a road id may not contain '/', ':' or '>'");
    road.start = rr.point("start", kCoordLimit_m);
    road.heading_rad = deg_to_rad(rr.number("heading_deg", -360.0, 360.0));
    const int lanes = rr.integer("lanes", 1, 16);
    road.lane_widths_m = per_lane(rr, "lane_width_m", "lane_widths_m", lanes, default_width, 1.0, 10.0);
    road.speed_limits_mps = per_lane(rr, "speed_limit_mps", "speed_limits_mps", lanes, default_limit, 0.5, 70.0);
    road.lane_change_allowed = rr.boolean("lane_change", true);
    const auto segs = rr.list("segments");
    if (segs.empty()) rr.fail("segments", "expected at least one segment");
    for (const YamlReader& s : segs) road.segments.push_back(read_segment(s));
    road.next = rr.string("next", "");
    road.next_where = rr.where("next");
    rr.finish();
    net.roads.push_back(std::move(road));
  }
  if (net.roads.empty()) r.fail("roads", "expected at least one road");
  if (const auto js = r.optional_child("junctions")) {
    for (const YamlReader& jr : js->items()) {
      jr.expect_map();
      JunctionSpec j;
      j.where = jr.where();
      j.id = jr.string("id");
      if (const auto m = jr.optional_child("major_roads"))
        for (const YamlReader& x : m->items()) j.major_roads.push_back(x.as_string());
      if (const auto sl = jr.optional_child("speed_limits")) {
        sl->expect_map();
        j.straight_speed_mps = sl->number("straight_mps", 0.5, 70.0, j.straight_speed_mps);
        j.left_speed_mps = sl->number("left_mps", 0.5, 70.0, j.left_speed_mps);
        j.right_speed_mps = sl->number("right_mps", 0.5, 70.0, j.right_speed_mps);
        sl->finish();
      }
      j.turn_threshold_rad = deg_to_rad(jr.number("turn_threshold_deg", 1.0, 89.0, rad_to_deg(j.turn_threshold_rad)));
      for (const YamlReader& cr : jr.list("connections")) {
        cr.expect_map();
        ConnectionSpec c{cr.string("from"), cr.string("to"), {}, cr.where()};
        if (const auto sh = cr.optional_child("shape")) c.shape = read_points(*sh, 2);
        cr.finish();
        j.connections.push_back(std::move(c));
      }
      jr.finish();
      net.junctions.push_back(std::move(j));
    }
  }
  if (const auto ls = r.optional_child("lane_links")) {
    for (const YamlReader& lr : ls->items()) {
      lr.expect_map();
      LaneLinkSpec l{lr.string("lane"), lr.string("left"), lr.boolean("change_allowed", true), lr.where()};
      lr.finish();
      net.lane_links.push_back(std::move(l));
    }
  }
  r.finish();
  return net;
}

FlowSpec read_flow(const YamlReader& r, const DriverParams& defaults, const LaneGraph& graph) {
  r.expect_map();
  FlowSpec f;
  f.where = r.where();
  f.id = r.string("id");
  f.from = r.string("from");
  f.to = r.string("to");
  const LaneId from = resolve_lane(graph, f.from, r.where("from"));
  const LaneId to = resolve_lane(graph, f.to, r.where("to"));
  r.child("rate_vph");  // required: there is no sensible default traffic volume
  std::tie(f.rate_min_vph, f.rate_max_vph) = r.range("rate_vph", 1.0, 7200.0, {f.rate_min_vph, f.rate_max_vph});
  const std::string spacing = r.string("spacing", "even");
  if (spacing == "even") f.spacing = FlowSpec::Spacing::kEven;
  else if (spacing == "random") f.spacing = FlowSpec::Spacing::kRandom;
  else r.fail("spacing", "expected even or random, got \"" + spacing + "\"");
  std::tie(f.begin_min_s, f.begin_max_s) = r.range("begin_s", 0.0, 3600.0, {0.0, 0.0});
  if (r.has("speed_cap_mps")) f.speed_cap_mps = r.number("speed_cap_mps", 0.5, 70.0);
  else r.optional_child("speed_cap_mps");
  f.lane_changes = r.boolean("lane_changes", true);
  f.driver = defaults;
  read_overrides(r, "driver", f.driver);
  r.finish();
  f.route = graph.shortest_route(from, to);
  if (f.route.empty()) r.fail("to", "lane \"" + f.to + "\" cannot be reached from \"" + f.from + "\": expected a connected route");
  return f;
}

TrafficSpec read_traffic(const YamlReader& r, const LaneGraph& graph) {
  r.expect_map();
  TrafficSpec t;
  read_overrides(r, "vehicle", t.vehicle);
  read_overrides(r, "driver", t.driver);
  std::set<std::string> ids;
  for (const YamlReader& fr : r.list("flows")) {
    t.flows.push_back(read_flow(fr, t.driver, graph));
    if (!ids.insert(t.flows.back().id).second) fr.fail("id", "duplicate flow id \"" + t.flows.back().id + "\"");
  }
  const int n = static_cast<int>(t.flows.size());
  t.selection = {n == 0 ? 0 : 1, n};
  if (const auto s = r.optional_child("select")) {
    s->expect_map();
    t.selection.min_flows = s->integer("min", 0, n);
    t.selection.max_flows = s->integer("max", t.selection.min_flows, n);
    s->finish();
  } else {
    t.selection.min_flows = n;  // no selection: every flow runs
  }
  r.finish();
  return t;
}

EgoSpec read_ego(const YamlReader& r, const LaneGraph& graph) {
  r.expect_map();
  EgoSpec e;
  e.where = r.where();
  e.start.position = r.point("start", kCoordLimit_m);
  const std::optional<double> heading =
      r.has("heading_deg") ? std::optional<double>(deg_to_rad(r.number("heading_deg", -360.0, 360.0))) : std::nullopt;
  if (!heading) r.optional_child("heading_deg");
  e.start_time_s = r.number("start_time_s", 0.0, 3600.0, 0.0);
  e.start_speed_mps = r.number("speed_mps", 0.0, 70.0, e.start_speed_mps);
  e.goal = r.point("goal", kCoordLimit_m);
  e.goal_radius_m = r.number("goal_radius_m", 0.1, 50.0, e.goal_radius_m);
  e.length_m = r.number("length_m", 0.5, 20.0, e.length_m);
  e.width_m = r.number("width_m", 0.5, 4.0, e.width_m);
  std::tie(e.takeover_min_m, e.takeover_max_m) = r.range("takeover_m", 0.0, 100.0, {e.takeover_min_m, e.takeover_max_m});
  r.finish();

  auto describe = [](Vec2 p) {
    std::ostringstream o;
    o << "(" << p.x << ", " << p.y << ")";
    return o.str();
  };
  const auto start = graph.project(e.start.position, heading);
  if (!start || !start->inside)
    r.fail("start", "the point " + describe(e.start.position) + " is off every lane: expected a point on a lane");
  if (graph.lane(start->lane).is_connector())
    r.fail("start", "the point " + describe(e.start.position) + " is inside a junction: expected a road lane");
  e.start_lane = start->lane;
  const double lane_heading = graph.lane(e.start_lane).centre.heading(start->s_m);
  e.start.heading_rad = heading.value_or(lane_heading);
  if (std::abs(wrap_angle(e.start.heading_rad - lane_heading)) > deg_to_rad(45.0))
    r.fail("heading_deg", "the start heading is more than 45 deg off its lane \"" + graph.lane(e.start_lane).name + "\"");
  const auto goal = graph.project(e.goal, std::nullopt);
  if (!goal || !goal->inside)
    r.fail("goal", "the point " + describe(e.goal) + " is off every lane: expected a point on a lane");
  e.goal_lane = goal->lane;
  e.route = graph.shortest_route(e.start_lane, e.goal_lane);
  if (e.route.empty())
    r.fail("goal", "the goal lane \"" + graph.lane(e.goal_lane).name + "\" cannot be reached from the start lane \"" +
                       graph.lane(e.start_lane).name + "\"");
  // Lanes are one-way: a goal behind the start along the route is never reached, and one within
  // the goal radius of the start ends every episode at its first step.
  const double along = graph.route_distance_m(e.route, graph.project_on_lane(e.start_lane, e.start.position),
                                              graph.project_on_lane(e.goal_lane, e.goal));
  if (along <= 0.0) {
    std::ostringstream m;
    m << "the goal " << describe(e.goal) << " lies " << -along << " m behind the start along the one-way lanes: expected a goal ahead of the start";
    r.fail("goal", m.str());
  }
  if (distance(e.start.position, e.goal) <= e.goal_radius_m || along <= e.goal_radius_m) {
    std::ostringstream m;
    m << "the goal " << describe(e.goal) << " is within goal_radius_m = " << e.goal_radius_m
      << " m of the start: expected a goal farther away than its radius";
    r.fail("goal", m.str());
  }
  return e;
}

}  // namespace

Scenario parse_scenario(const std::string& yaml_text, const std::string& file_label) {
  const YamlReader root = YamlReader::parse(yaml_text, file_label);
  root.expect_map();
  Scenario sc;
  sc.source_file = file_label;
  sc.name = root.string("name");
  sc.description = root.string("description", "");
  read_overrides(root, "simulation", sc.simulation);
  sc.network = read_network(root.child("network"));
  sc.graph = build_lane_graph(sc.network);
  sc.ego = read_ego(root.child("ego"), sc.graph);
  if (const auto t = root.optional_child("traffic")) sc.traffic = read_traffic(*t, sc.graph);
  root.finish();
  return sc;
}

Scenario load_scenario(const std::filesystem::path& file) {
  return parse_scenario(read_input_file(file, "the scenario file"), file.string());
}

std::string dump_parameters(const Scenario& scenario) {
  // describe() takes non-const references (one key list for load and dump): dump copies.
  SimulationParams simulation = scenario.simulation;
  VehicleParams vehicle = scenario.traffic.vehicle;
  DriverParams driver = scenario.traffic.driver;
  std::string out = "simulation:\n" + indented(dump_yaml(describe(simulation), true), 1);
  out += "traffic:\n  vehicle:\n" + indented(dump_yaml(describe(vehicle), true), 2);
  out += "  driver:\n" + indented(dump_yaml(describe(driver), true), 2);
  if (!scenario.traffic.flows.empty()) {
    out += "  flows:\n";
    for (const FlowSpec& f : scenario.traffic.flows) {
      DriverParams flow_driver = f.driver;
      out += "    " + f.id + ":\n      driver:\n" + indented(dump_yaml(describe(flow_driver), false), 4);
    }
  }
  return out;
}

}  // namespace interplay::sim
