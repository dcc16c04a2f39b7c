#include "eval/summary.hpp"

#include <map>
#include <sstream>

namespace interplay::app {

namespace {

struct Counts {
  int road_lanes = 0, connectors = 0;
  double road_length_m = 0.0;
  std::map<std::string, int> turns;
};

Counts count(const sim::LaneGraph& g) {
  Counts c;
  for (const sim::Lane& l : g.lanes()) {
    if (l.is_connector()) {
      ++c.connectors;
      ++c.turns[sim::to_string(l.turn)];
    } else {
      ++c.road_lanes;
      c.road_length_m += l.length_m();
    }
  }
  return c;
}

double route_length(const sim::Scenario& sc) {
  const auto& g = sc.graph;
  const auto from = g.project_on_lane(sc.ego.start_lane, sc.ego.start.position);
  const auto to = g.project_on_lane(sc.ego.goal_lane, sc.ego.goal);
  return g.route_distance_m(sc.ego.route, from, to);
}

std::string rate_text(const sim::FlowSpec& f) {
  std::ostringstream o;
  o << f.rate_min_vph;
  if (f.rate_max_vph != f.rate_min_vph) o << "-" << f.rate_max_vph;
  o << " veh/h " << (f.spacing == sim::FlowSpec::Spacing::kEven ? "even" : "random") << ", begin " << f.begin_min_s;
  if (f.begin_max_s != f.begin_min_s) o << "-" << f.begin_max_s;
  o << " s";
  if (f.speed_cap_mps) o << ", cap " << *f.speed_cap_mps << " m/s";
  if (!f.lane_changes) o << ", keeps its lane";
  return o.str();
}

}  // namespace

std::string summary_text(const sim::Scenario& sc) {
  const auto& g = sc.graph;
  const Counts c = count(g);
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(1);
  o << sc.source_file.string() << ": OK - " << sc.name;
  if (!sc.description.empty()) o << " (" << sc.description << ")";
  o << "\nnetwork: " << sc.network.roads.size() << " roads, " << c.road_lanes << " lanes (" << c.road_length_m
    << " m), " << sc.network.junctions.size() << " junctions, " << c.connectors << " connectors, "
    << g.conflicts().size() << " conflict zones\n";
  for (const sim::RoadSpec& r : sc.network.roads) {
    const sim::Lane& l0 = g.lane(*g.find_lane(r.id + "/0"));
    o << "  road " << r.id << ": " << r.lane_widths_m.size() << " lane" << (r.lane_widths_m.size() > 1 ? "s" : "")
      << ", " << l0.length_m() << " m, " << r.speed_limits_mps.front() << " m/s";
    if (!r.next.empty()) o << ", continues as " << r.next;
    o << "\n";
  }
  for (const sim::JunctionSpec& j : sc.network.junctions) {
    std::map<std::string, int> turns;
    int conflicts = 0;
    for (const sim::Lane& l : g.lanes())
      if (l.junction == j.id) ++turns[sim::to_string(l.turn)];
    for (const sim::Conflict& cf : g.conflicts())
      if (g.lane(cf.lane_a).junction == j.id) ++conflicts;
    o << "  junction " << j.id << ": " << j.connections.size() << " movements (";
    bool first = true;
    for (const auto& [turn, n] : turns) {
      o << (first ? "" : ", ") << n << " " << turn;
      first = false;
    }
    o << "), " << conflicts << " conflicts, major roads:";
    for (const auto& m : j.major_roads) o << " " << m;
    o << "\n";
  }
  o << "traffic: " << sc.traffic.flows.size() << " flows, " << sc.traffic.selection.min_flows << "-"
    << sc.traffic.selection.max_flows << " per episode\n";
  for (const sim::FlowSpec& f : sc.traffic.flows)
    o << "  flow " << f.id << ": " << f.from << " -> " << f.to << ", " << rate_text(f) << "\n";
  o << "ego: start (" << sc.ego.start.position.x << ", " << sc.ego.start.position.y << ") on "
    << g.lane(sc.ego.start_lane).name << " at " << sc.ego.start_speed_mps << " m/s after " << sc.ego.start_time_s
    << " s; goal (" << sc.ego.goal.x << ", " << sc.ego.goal.y << ") r " << sc.ego.goal_radius_m << " m on "
    << g.lane(sc.ego.goal_lane).name << "; route " << sc.ego.route.size() << " lanes, " << route_length(sc)
    << " m\n";
  return o.str();
}

nlohmann::json summary_json(const sim::Scenario& sc) {
  const auto& g = sc.graph;
  const Counts c = count(g);
  nlohmann::json j;
  j["file"] = sc.source_file.string();
  j["name"] = sc.name;
  j["description"] = sc.description;
  j["valid"] = true;
  j["network"] = {{"roads", sc.network.roads.size()},
                  {"lanes", c.road_lanes},
                  {"lane_length_m", c.road_length_m},
                  {"junctions", sc.network.junctions.size()},
                  {"connectors", c.connectors},
                  {"conflicts", g.conflicts().size()},
                  {"connector_turns", c.turns}};
  nlohmann::json lanes = nlohmann::json::array();
  for (const sim::Lane& l : g.lanes())
    lanes.push_back({{"name", l.name},
                     {"length_m", l.length_m()},
                     {"width_m", l.width_m},
                     {"speed_limit_mps", l.speed_limit_mps},
                     {"turn", sim::to_string(l.turn)}});
  j["lanes"] = lanes;
  nlohmann::json flows = nlohmann::json::array();
  for (const sim::FlowSpec& f : sc.traffic.flows)
    flows.push_back({{"id", f.id},
                     {"from", f.from},
                     {"to", f.to},
                     {"rate_vph", {f.rate_min_vph, f.rate_max_vph}},
                     {"spacing", f.spacing == sim::FlowSpec::Spacing::kEven ? "even" : "random"},
                     {"begin_s", {f.begin_min_s, f.begin_max_s}},
                     {"route_lanes", f.route.size()}});
  j["traffic"] = {{"flows", flows},
                  {"select_min", sc.traffic.selection.min_flows},
                  {"select_max", sc.traffic.selection.max_flows}};
  j["ego"] = {{"start", {sc.ego.start.position.x, sc.ego.start.position.y}},
              {"start_lane", g.lane(sc.ego.start_lane).name},
              {"start_time_s", sc.ego.start_time_s},
              {"goal", {sc.ego.goal.x, sc.ego.goal.y}},
              {"goal_lane", g.lane(sc.ego.goal_lane).name},
              {"route_length_m", route_length(sc)},
              {"route_lanes", sc.ego.route.size()}};
  return j;
}

}  // namespace interplay::app
