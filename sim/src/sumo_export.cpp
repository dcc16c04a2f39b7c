#include "interplay/sim/sumo_export.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

namespace interplay::sim {

namespace {

std::string num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.3f", v + 0.0);
  return b;
}

// XML attribute text (ids come from scenario files and may hold anything).
std::string attr(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

std::pair<std::string, int> split_lane(const std::string& ref) {
  const auto slash = ref.rfind('/');
  return {ref.substr(0, slash), std::stoi(ref.substr(slash + 1))};
}

// SUMO's normc(mean, dev, min, max) for a normal draw, else the value (the mean of a uniform).
std::string sumo_dist(const Distribution& d) {
  if (d.kind == Distribution::Kind::kNormal)
    return "normc(" + num(d.a) + "," + num(d.b) + "," + num(d.min) + "," + num(d.max) + ")";
  return num(d.mean());
}

struct RoadGeometry {
  std::vector<Vec2> centre;  // the cross-section's centre (SUMO spreadType="center")
  double width = 0.0;
};

}  // namespace

SumoExport export_sumo(const Scenario& sc, const std::vector<FlowRealisation>& flows, const std::string& name, double end_s) {
  const NetworkSpec& net = sc.network;
  const LaneGraph& g = sc.graph;
  std::map<std::string, const RoadSpec*> roads;
  for (const RoadSpec& r : net.roads) roads[r.id] = &r;

  // Each road's centre line: lane 0's centre moved left by half the width of the lanes beside it.
  std::map<std::string, RoadGeometry> geo;
  for (const RoadSpec& r : net.roads) {
    RoadGeometry rg;
    for (double w : r.lane_widths_m) rg.width += w;
    const Lane& l0 = g.lane(*g.find_lane(r.id + "/0"));
    const double shift = 0.5 * (rg.width - r.lane_widths_m.front());
    const double len = l0.length_m();
    const int n = std::max(1, static_cast<int>(std::ceil(len / 2.0)));
    for (int i = 0; i <= n; ++i) rg.centre.push_back(l0.centre.pose(len * i / n, shift).position);
    geo[r.id] = rg;
  }

  // Nodes: a junction is one node; a road continued by `next` shares its end node with the next
  // road's start; an acceleration lane that ends beside a lane continued by `next` ends at that
  // node too (SUMO's merge: the ramp lane's connectors join the next road's lanes); other ends are
  // their own nodes.
  std::map<std::string, std::string> from_node, to_node;
  std::map<std::string, Vec2> node_pos;
  std::map<std::string, std::vector<Vec2>> junction_points;
  std::map<std::string, std::string> junction_of_from, junction_of_to;  // road -> junction id
  for (const JunctionSpec& j : net.junctions)
    for (const ConnectionSpec& c : j.connections) {
      junction_of_from[split_lane(c.from).first] = j.id;
      junction_of_to[split_lane(c.to).first] = j.id;
    }
  std::map<std::string, std::string> merges_into;  // road ending beside a continued lane -> the continuing road
  for (const LaneLinkSpec& ll : net.lane_links) {
    const std::string a = split_lane(ll.lane).first, b = split_lane(ll.left).first;
    if (roads.count(a) && roads.count(b) && roads.at(a)->next.empty() && !junction_of_from.count(a) && !roads.at(b)->next.empty())
      merges_into[a] = b;
  }
  for (const RoadSpec& r : net.roads) {
    const RoadGeometry& rg = geo[r.id];
    if (junction_of_to.count(r.id)) {
      from_node[r.id] = junction_of_to[r.id];
      junction_points[junction_of_to[r.id]].push_back(rg.centre.front());
    } else {
      from_node[r.id] = r.id + ".start";
      node_pos[r.id + ".start"] = rg.centre.front();
    }
  }
  for (const RoadSpec& r : net.roads) {
    const RoadGeometry& rg = geo[r.id];
    if (junction_of_from.count(r.id)) {
      to_node[r.id] = junction_of_from[r.id];
      junction_points[junction_of_from[r.id]].push_back(rg.centre.back());
    } else if (!r.next.empty()) {
      to_node[r.id] = from_node[r.next];
    } else if (merges_into.count(r.id)) {
      to_node[r.id] = from_node[roads.at(merges_into[r.id])->next];
    } else {
      to_node[r.id] = r.id + ".end";
      node_pos[r.id + ".end"] = rg.centre.back();
    }
  }
  for (const auto& [id, pts] : junction_points) {
    Vec2 c{0, 0};
    for (const Vec2& p : pts) c = c + p;
    node_pos[id] = {c.x / static_cast<double>(pts.size()), c.y / static_cast<double>(pts.size())};
  }

  SumoExport out;
  std::ostringstream nod, edg, con, rou, cfg;
  nod << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<!-- " << attr(sc.name) << ": written by interplay export-sumo -->\n<nodes>\n";
  std::set<std::string> junction_ids;
  for (const JunctionSpec& j : net.junctions) junction_ids.insert(j.id);
  // Junctions are priority junctions (right of way from the edges' priorities, major roads 2);
  // netconvert types the other nodes itself (dead ends, plain continuations).
  for (const auto& [id, p] : node_pos)
    nod << "  <node id=\"" << attr(id) << "\" x=\"" << num(p.x) << "\" y=\"" << num(p.y) << "\""
        << (junction_ids.count(id) ? " type=\"priority\"" : "") << "/>\n";
  nod << "</nodes>\n";

  std::set<std::string> major;
  for (const JunctionSpec& j : net.junctions) major.insert(j.major_roads.begin(), j.major_roads.end());
  edg << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<edges>\n";
  for (const RoadSpec& r : net.roads) {
    const RoadGeometry& rg = geo[r.id];
    edg << "  <edge id=\"" << attr(r.id) << "\" from=\"" << attr(from_node[r.id]) << "\" to=\"" << attr(to_node[r.id])
        << "\" priority=\"" << (major.count(r.id) ? 2 : 1) << "\" numLanes=\"" << r.lane_widths_m.size() << "\" speed=\""
        << num(r.speed_limits_mps.front()) << "\" spreadType=\"center\" shape=\"";
    for (std::size_t i = 0; i < rg.centre.size(); ++i) edg << (i ? " " : "") << num(rg.centre[i].x) << "," << num(rg.centre[i].y);
    edg << "\">\n";
    for (std::size_t i = 0; i < r.lane_widths_m.size(); ++i) {
      edg << "    <lane index=\"" << i << "\" speed=\"" << num(r.speed_limits_mps[i]) << "\" width=\"" << num(r.lane_widths_m[i]) << "\"";
      if (!r.lane_change_allowed) edg << " changeLeft=\"ignoring\" changeRight=\"ignoring\"";
      edg << "/>\n";
    }
    edg << "  </edge>\n";
  }
  edg << "</edges>\n";

  con << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<connections>\n";
  for (const RoadSpec& r : net.roads) {
    if (!r.next.empty()) {
      const std::size_t n = std::min(r.lane_widths_m.size(), roads.at(r.next)->lane_widths_m.size());
      for (std::size_t i = 0; i < n; ++i)
        con << "  <connection from=\"" << attr(r.id) << "\" to=\"" << attr(r.next) << "\" fromLane=\"" << i << "\" toLane=\"" << i << "\"/>\n";
    }
    if (merges_into.count(r.id)) {
      const std::string& next = roads.at(merges_into[r.id])->next;
      for (std::size_t i = 0; i < roads.at(next)->lane_widths_m.size(); ++i)
        con << "  <connection from=\"" << attr(r.id) << "\" to=\"" << attr(next) << "\" fromLane=\"0\" toLane=\"" << i << "\"/>\n";
    }
  }
  for (const JunctionSpec& j : net.junctions)
    for (const ConnectionSpec& c : j.connections) {
      const auto [fr, fl] = split_lane(c.from);
      const auto [tr, tl] = split_lane(c.to);
      con << "  <connection from=\"" << attr(fr) << "\" to=\"" << attr(tr) << "\" fromLane=\"" << fl << "\" toLane=\"" << tl << "\"/>\n";
    }
  con << "</connections>\n";

  // Flows as SMARTS writes them: one Krauss vType per flow with its driver's values, departing at
  // the fastest safe speed, random spacing as SUMO's probability.
  rou << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<routes>\n";
  const VehicleParams& veh = sc.traffic.vehicle;
  for (const FlowRealisation& fr : flows) {
    const FlowSpec& f = sc.traffic.flows[static_cast<std::size_t>(fr.flow)];
    const IdmParams& idm = f.driver.idm;
    rou << "  <vType id=\"t_" << attr(f.id) << "\" carFollowModel=\"Krauss\" accel=\"" << num(idm.max_accel_mps2.mean())
        << "\" decel=\"" << num(idm.comfort_decel_mps2.mean()) << "\" emergencyDecel=\"" << num(idm.emergency_decel_mps2)
        << "\" tau=\"" << num(idm.sumo_tau_s) << "\" minGap=\"" << num(idm.min_gap_m.mean()) << "\" sigma=\""
        << num(idm.dawdle_sigma.mean()) << "\" speedFactor=\"" << sumo_dist(idm.desired_speed_factor) << "\" length=\""
        << num(veh.length_m) << "\" width=\"" << num(veh.width_m) << "\"";
    if (f.speed_cap_mps) rou << " maxSpeed=\"" << num(*f.speed_cap_mps) << "\"";
    if (!f.lane_changes) rou << " lcStrategic=\"-1\" lcSpeedGain=\"0\" lcKeepRight=\"0\" lcCooperative=\"0\"";
    rou << "/>\n";
  }
  // SUMO reads flows in order of their begin times (and ignores one out of order).
  std::vector<FlowRealisation> by_begin = flows;
  std::stable_sort(by_begin.begin(), by_begin.end(), [](const FlowRealisation& a, const FlowRealisation& b) { return a.begin_s < b.begin_s; });
  for (const FlowRealisation& fr : by_begin) {
    const FlowSpec& f = sc.traffic.flows[static_cast<std::size_t>(fr.flow)];
    std::vector<std::string> edges;
    for (LaneId l : f.route) {
      const Lane& lane = g.lane(l);
      if (lane.is_connector()) continue;
      if (edges.empty() || edges.back() != lane.road) edges.push_back(lane.road);
    }
    rou << "  <flow id=\"" << attr(f.id) << "\" type=\"t_" << attr(f.id) << "\" begin=\"" << num(fr.begin_s) << "\" end=\""
        << num(end_s) << "\" ";
    if (f.spacing == FlowSpec::Spacing::kRandom) rou << "probability=\"" << num(fr.rate_vph / 3600.0) << "\"";
    else rou << "vehsPerHour=\"" << num(fr.rate_vph) << "\"";
    rou << " departLane=\"" << split_lane(f.from).second << "\" departSpeed=\"max\" arrivalLane=\"" << split_lane(f.to).second
        << "\">\n    <route edges=\"";
    for (std::size_t i = 0; i < edges.size(); ++i) rou << (i ? " " : "") << attr(edges[i]);
    rou << "\"/>\n  </flow>\n";
  }
  rou << "</routes>\n";

  cfg << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<configuration>\n  <input>\n    <net-file value=\"" << attr(name)
      << ".net.xml\"/>\n    <route-files value=\"" << attr(name) << ".rou.xml\"/>\n  </input>\n  <time>\n    <begin value=\"0\"/>\n"
      << "    <end value=\"" << num(end_s) << "\"/>\n    <step-length value=\"" << num(sc.simulation.step_s) << "\"/>\n  </time>\n"
      << "</configuration>\n";
  out.nodes = nod.str();
  out.edges = edg.str();
  out.connections = con.str();
  out.routes = rou.str();
  out.config = cfg.str();
  return out;
}

}  // namespace interplay::sim
