#include "interplay/sim/sumo_import.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include "interplay/sim/config_error.hpp"
#include "interplay/sim/geometry.hpp"
#include "xml_reader.hpp"

namespace interplay::sim {

namespace {

constexpr double kJoin_m = 0.01;               // lanes that meet this closely continue each other (`next`)
constexpr double kJoinHeading_rad = 0.017453;  // 1 deg
constexpr double kTurn_rad = 0.5236;           // interplay's turn threshold (30 deg)

struct SumoLane {
  std::string id;
  int index = 0;
  double speed = 13.89, width = 3.2;
  std::vector<Vec2> shape;
  bool cars = true;              // passenger cars may use it
  bool change_left = true, change_right = true;
  int line = 0;
};

struct SumoEdge {
  std::string id, function, from, to;
  std::vector<SumoLane> lanes;  // by SUMO index
  int line = 0;
  // interplay's road: its car lanes (SUMO indices, right to left) and id
  std::vector<int> car_lanes;
  std::string road;
  std::string next;  // a lane-for-lane continuation
};

struct SumoJunction {
  std::string id, type;
  int line = 0;
};

struct SumoConnection {
  std::string from, to, via, dir, state;
  int from_lane = 0, to_lane = 0, line = 0;
};

// One movement between the car lanes of two normal edges, through a node.
struct Movement {
  const SumoConnection* c = nullptr;
  std::vector<Vec2> shape;  // the internal lanes' shapes, chained
  double speed = 0.0;       // the first internal lane's limit
};

std::string num(double v) {
  char b[48];
  std::snprintf(b, sizeof b, "%.3f", v + 0.0);
  std::string s = b;
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s == "-0" ? "0" : s;
}

// A YAML double-quoted scalar.
std::string quote(const std::string& s) {
  std::string o = "\"";
  for (unsigned char c : s) {
    if (c == '"' || c == '\\') {
      o += '\\';
      o += static_cast<char>(c);
    } else if (c < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\x%02x", c);
      o += b;
    } else {
      o += static_cast<char>(c);
    }
  }
  return o + "\"";
}

bool has_word(const std::string& list, const std::string& w) {
  std::istringstream in(list);
  std::string x;
  while (in >> x)
    if (x == w) return true;
  return false;
}

class Importer {
 public:
  explicit Importer(const SumoImportOptions& o) : o_(o) {}

  SumoImport run(const std::string& net_text, const std::string* routes_text) {
    read_net(parse_xml(net_text, o_.net_file));
    make_roads();
    collect_movements();
    decide_nodes();
    if (routes_text) read_routes(parse_xml(*routes_text, o_.routes_file));
    write();
    return std::move(out_);
  }

 private:
  [[noreturn]] void fail(int line, const std::string& what, const std::string& file = "") const {
    throw ConfigError({file.empty() ? o_.net_file : file, line, ""}, what);
  }

  std::string need(const XmlElement& e, const std::string& key, const std::string& file = "") const {
    const auto v = e.attr(key);
    if (!v || v->empty()) fail(e.line, "<" + e.name + ">: expected the attribute " + key, file);
    return *v;
  }

  double number(const XmlElement& e, const std::string& key, double fallback, double lo, double hi, const std::string& file = "") const {
    const auto v = e.attr(key);
    if (!v) return fallback;
    std::size_t used = 0;
    double x = 0;
    try {
      x = std::stod(*v, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != v->size() || !std::isfinite(x) || x < lo || x > hi) {
      std::ostringstream m;
      m << "<" << e.name << "> " << key << "=\"" << *v << "\": expected a number in [" << lo << ", " << hi << "]";
      fail(e.line, m.str(), file);
    }
    return x;
  }

  int integer(const XmlElement& e, const std::string& key, int lo, int hi, const std::string& file = "") const {
    const double x = number(e, key, -1e300, lo, hi, file);
    if (x == -1e300) fail(e.line, "<" + e.name + ">: expected the attribute " + key, file);
    if (x != std::floor(x)) fail(e.line, "<" + e.name + "> " + key + ": expected a whole number", file);
    return static_cast<int>(x);
  }

  std::vector<Vec2> shape(const XmlElement& e, std::size_t min_points = 2) const {
    std::vector<Vec2> pts;
    std::istringstream in(need(e, "shape"));
    std::string p;
    while (in >> p) {
      double xyz[3] = {0, 0, 0};
      int n = 0;
      std::size_t at = 0;
      for (; n < 3 && at <= p.size(); ++n) {
        const std::size_t comma = p.find(',', at);
        const std::string part = p.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
        std::size_t used = 0;
        try {
          xyz[n] = std::stod(part, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used == 0 || used != part.size() || !std::isfinite(xyz[n]) || std::abs(xyz[n]) > 1e6)
          fail(e.line, "<" + e.name + " id=\"" + e.attr("id").value_or("") + "\"> shape: \"" + p +
                           "\" is not a point x,y[,z] of finite coordinates within 1e6 m");
        if (comma == std::string::npos) {
          ++n;
          break;
        }
        at = comma + 1;
      }
      if (n < 2) fail(e.line, "<" + e.name + "> shape: \"" + p + "\" is not a point x,y");
      if (pts.size() >= 100000) fail(e.line, "<" + e.name + "> shape: more than 100000 points");
      const Vec2 q{xyz[0], xyz[1]};
      if (pts.empty() || distance(pts.back(), q) > 1e-3) pts.push_back(q);
    }
    if (pts.size() < min_points)
      fail(e.line, "<" + e.name + " id=\"" + e.attr("id").value_or("") + "\"> shape: expected at least two distinct points");
    return pts;
  }

  void read_net(const XmlElement& root) {
    if (root.name != "net") fail(root.line, "expected a SUMO network (<net>), got <" + root.name + ">");
    for (const XmlElement& e : root.children) {
      if (e.name == "edge") {
        SumoEdge ed;
        ed.id = need(e, "id");
        ed.function = e.attr("function").value_or("normal");
        ed.line = e.line;
        if (ed.function == "normal") {
          ed.from = need(e, "from");
          ed.to = need(e, "to");
        }
        for (const XmlElement& l : e.children) {
          if (l.name != "lane") continue;
          SumoLane ln;
          ln.id = need(l, "id");
          ln.index = integer(l, "index", 0, 63);
          ln.speed = number(l, "speed", 13.89, 0.0, 1000.0);
          ln.width = number(l, "width", 3.2, 0.1, 100.0);
          // An internal lane may be a point: SUMO joins continuing lanes through a junction of no extent.
          ln.shape = shape(l, ed.function == "internal" ? 1 : 2);
          ln.line = l.line;
          const std::string allow = l.attr("allow").value_or(""), disallow = l.attr("disallow").value_or("");
          ln.cars = (allow.empty() || has_word(allow, "passenger") || has_word(allow, "all")) && !has_word(disallow, "passenger") &&
                    !has_word(disallow, "all");
          if (const auto c = l.attr("changeLeft")) ln.change_left = has_word(*c, "passenger") || has_word(*c, "all");
          if (const auto c = l.attr("changeRight")) ln.change_right = has_word(*c, "passenger") || has_word(*c, "all");
          if (ln.index != static_cast<int>(ed.lanes.size()))
            fail(l.line, "<lane id=\"" + ln.id + "\">: index " + std::to_string(ln.index) + " out of order (expected " +
                             std::to_string(ed.lanes.size()) + ")");
          ed.lanes.push_back(std::move(ln));
        }
        if (ed.lanes.empty()) fail(e.line, "<edge id=\"" + ed.id + "\">: expected at least one <lane>");
        for (const SumoLane& ln : ed.lanes) lane_edge_[ln.id] = {ed.id, ln.index};
        if (!edges_.emplace(ed.id, std::move(ed)).second) fail(e.line, "edge \"" + need(e, "id") + "\" defined twice");
        order_.push_back(need(e, "id"));
      } else if (e.name == "junction") {
        SumoJunction j{need(e, "id"), e.attr("type").value_or("priority"), e.line};
        junctions_[j.id] = j;
      } else if (e.name == "connection") {
        SumoConnection c;
        c.from = need(e, "from");
        c.to = need(e, "to");
        c.from_lane = integer(e, "fromLane", 0, 63);
        c.to_lane = integer(e, "toLane", 0, 63);
        c.via = e.attr("via").value_or("");
        c.dir = e.attr("dir").value_or("s");
        c.state = e.attr("state").value_or("M");
        c.line = e.line;
        connections_.push_back(c);
      }
    }
    if (edges_.empty()) fail(root.line, "the network has no <edge>");
    for (const SumoConnection& c : connections_) {
      for (const auto& [edge, lane] : {std::pair{c.from, c.from_lane}, std::pair{c.to, c.to_lane}}) {
        const auto it = edges_.find(edge);
        if (it == edges_.end()) fail(c.line, "<connection>: unknown edge \"" + edge + "\"");
        if (lane >= static_cast<int>(it->second.lanes.size()))
          fail(c.line, "<connection>: edge \"" + edge + "\" has no lane " + std::to_string(lane));
      }
      if (!c.via.empty() && !lane_edge_.count(c.via)) fail(c.line, "<connection> via=\"" + c.via + "\": unknown lane");
    }
  }

  void make_roads() {
    std::set<std::string> ids;
    int without_cars = 0;
    for (const std::string& id : order_) {
      SumoEdge& e = edges_.at(id);
      if (e.function == "internal") continue;
      if (e.function != "normal") {  // walkingarea, crossing, connector
        ++left_out_[e.function];
        continue;
      }
      for (const SumoLane& l : e.lanes)
        if (l.cars) e.car_lanes.push_back(l.index);
      if (e.car_lanes.empty()) {
        ++without_cars;
        continue;
      }
      for (std::size_t k = 1; k < e.car_lanes.size(); ++k)
        if (e.car_lanes[k] != e.car_lanes[k - 1] + 1)
          fail(e.line, "edge \"" + id + "\": its car lanes " + std::to_string(e.car_lanes[k - 1]) + " and " + std::to_string(e.car_lanes[k]) +
                           " are not side by side (a lane cars may not use lies between them): interplay's roads have adjacent lanes");
      std::string road = id;
      for (char& c : road)
        if (c == '/' || c == ':' || c == '>' || static_cast<unsigned char>(c) < 0x20) c = '_';
      if (road != id) out_.notes.push_back("edge \"" + id + "\" is road \"" + road + "\" (a road id may not contain '/', ':' or '>')");
      while (!ids.insert(road).second) road += "_";
      e.road = road;
      roads_.push_back(id);
    }
    if (roads_.empty()) fail(0, "the network has no edge with a lane for passenger cars");
    if (without_cars) out_.notes.push_back(std::to_string(without_cars) + " edges without a lane for passenger cars left out (sidewalks, rails, bike paths)");
    for (const auto& [f, n] : left_out_) out_.notes.push_back(std::to_string(n) + " " + f + " edges left out (interplay has no pedestrians)");
  }

  // The road lane of a SUMO lane of a normal edge (-1: not a car lane).
  int road_lane(const SumoEdge& e, int sumo_index) const {
    const auto it = std::find(e.car_lanes.begin(), e.car_lanes.end(), sumo_index);
    return it == e.car_lanes.end() ? -1 : static_cast<int>(it - e.car_lanes.begin());
  }

  const SumoLane& lane_of(const std::string& lane_id) const {
    const auto& [edge, index] = lane_edge_.at(lane_id);
    return edges_.at(edge).lanes[static_cast<std::size_t>(index)];
  }

  void collect_movements() {
    std::map<std::pair<std::string, int>, const SumoConnection*> from_internal;  // internal lane -> its onward connection
    for (const SumoConnection& c : connections_) {
      const SumoEdge& f = edges_.at(c.from);
      if (f.function == "internal") from_internal[{c.from, c.from_lane}] = &c;
    }
    int turnarounds = 0, foot = 0;
    for (const SumoConnection& c : connections_) {
      const SumoEdge& f = edges_.at(c.from);
      const SumoEdge& t = edges_.at(c.to);
      if (f.function != "normal" || t.function != "normal") continue;
      if (f.road.empty() || t.road.empty() || road_lane(f, c.from_lane) < 0 || road_lane(t, c.to_lane) < 0) {
        ++foot;
        continue;
      }
      if (c.dir == "t") {
        ++turnarounds;
        continue;
      }
      Movement m;
      m.c = &c;
      m.speed = lane_of(f.lanes[static_cast<std::size_t>(c.from_lane)].id).speed;
      std::string via = c.via;
      m.shape.push_back(f.lanes[static_cast<std::size_t>(c.from_lane)].shape.back());
      for (int hops = 0; !via.empty(); ++hops) {
        if (hops > 16) fail(c.line, "<connection from=\"" + c.from + "\">: its internal lanes (via) form a loop");
        const SumoLane& il = lane_of(via);
        if (hops == 0) m.speed = il.speed;
        for (const Vec2& p : il.shape)
          if (distance(p, m.shape.back()) > 1e-3) m.shape.push_back(p);
        const auto& [iedge, iindex] = lane_edge_.at(via);
        const auto next = from_internal.find({iedge, iindex});
        via = next == from_internal.end() ? std::string() : next->second->via;
      }
      const Vec2 end = t.lanes[static_cast<std::size_t>(c.to_lane)].shape.front();
      if (distance(end, m.shape.back()) > 1e-3) m.shape.push_back(end);
      by_node_[f.to].push_back(m);
    }
    if (turnarounds) out_.notes.push_back(std::to_string(turnarounds) + " turnaround connections left out (interplay has no U-turns at junctions)");
    if (foot) out_.notes.push_back(std::to_string(foot) + " connections to or from lanes cars may not use left out");
  }

  static double heading_at_end(const std::vector<Vec2>& s) {
    const Vec2 d = s[s.size() - 1] - s[s.size() - 2];
    return std::atan2(d.y, d.x);
  }
  static double heading_at_start(const std::vector<Vec2>& s) {
    const Vec2 d = s[1] - s[0];
    return std::atan2(d.y, d.x);
  }

  void decide_nodes() {
    for (auto& [node, moves] : by_node_) {
      const auto jt = junctions_.find(node);
      const std::string type = jt == junctions_.end() ? "priority" : jt->second.type;
      const int jline = jt == junctions_.end() ? 0 : jt->second.line;
      // A lane-for-lane continuation: one edge into one, every lane to the same lane, the lanes meeting.
      std::set<std::string> ins, outs;
      bool aligned = true;
      for (const Movement& m : moves) {
        ins.insert(m.c->from);
        outs.insert(m.c->to);
        const SumoEdge& f = edges_.at(m.c->from);
        const SumoEdge& t = edges_.at(m.c->to);
        const auto& fs = f.lanes[static_cast<std::size_t>(m.c->from_lane)].shape;
        const auto& ts = t.lanes[static_cast<std::size_t>(m.c->to_lane)].shape;
        aligned = aligned && road_lane(f, m.c->from_lane) == road_lane(t, m.c->to_lane) && distance(fs.back(), ts.front()) <= kJoin_m &&
                  std::abs(wrap_angle(heading_at_end(fs) - heading_at_start(ts))) <= kJoinHeading_rad;
      }
      if (ins.size() == 1 && outs.size() == 1 && aligned) {
        SumoEdge& f = edges_.at(*ins.begin());
        const SumoEdge& t = edges_.at(*outs.begin());
        if (f.car_lanes.size() == t.car_lanes.size() && moves.size() == f.car_lanes.size()) {
          f.next = t.road;
          ++out_.continuations;
          continue;
        }
      }
      static const std::set<std::string> kModelled{"priority", "zipper", "dead_end"};
      if (!kModelled.count(type)) {
        const std::string why = type.rfind("traffic_light", 0) == 0 ? "traffic lights are not modelled"
                                : type == "right_before_left" || type == "left_before_right"
                                    ? "interplay's junctions give way by road priority, not from the right or left"
                                : type == "allway_stop" ? "all-way stops are not modelled"
                                : type == "priority_stop" ? "stop signs are not modelled (a priority junction without them is)"
                                                          : "interplay models priority and zipper junctions only";
        fail(jline, "junction \"" + node + "\" is of type " + type + ": " + why +
                        " (netconvert can rebuild it as a priority junction: docs/import-sumo.md)");
      }
      if (through_junction(node, moves)) continue;
      for (const Movement& m : moves) {
        const std::string& st = m.c->state;
        const bool ok = type == "zipper" ? (st == "Z" || st == "M" || st == "m") : (st == "M" || st == "m");
        if (!ok)
          fail(m.c->line, "junction \"" + node + "\": connection " + m.c->from + "_" + std::to_string(m.c->from_lane) + " -> " + m.c->to +
                              "_" + std::to_string(m.c->to_lane) + " has link state " + st +
                              ": expected M or m (a priority junction's major and minor links)");
      }
      junction_order_.push_back(node);
    }
  }

  static double length(const std::vector<Vec2>& s) {
    double l = 0.0;
    for (std::size_t i = 1; i < s.size(); ++i) l += distance(s[i - 1], s[i]);
    return l;
  }

  // Splits a shape at half its length: (the first half, the second half), sharing the midpoint.
  static std::pair<std::vector<Vec2>, std::vector<Vec2>> halves(const std::vector<Vec2>& s) {
    double left = 0.5 * length(s);
    std::vector<Vec2> a{s.front()}, b;
    for (std::size_t i = 1; i < s.size(); ++i) {
      const double seg = distance(s[i - 1], s[i]);
      if (b.empty() && left <= seg) {
        const Vec2 mid = s[i - 1] + (s[i] - s[i - 1]) * (seg > 0 ? left / seg : 0.0);
        a.push_back(mid);
        b.push_back(mid);
      }
      if (b.empty()) {
        a.push_back(s[i]);
        left -= seg;
      } else {
        b.push_back(s[i]);
      }
    }
    return {a, b};
  }

  static void append(std::vector<Vec2>& to, const std::vector<Vec2>& pts) {
    for (const Vec2& p : pts)
      if (distance(p, to.back()) > 1e-3) to.push_back(p);
  }

  // A junction SUMO builds where interplay needs none: one edge T continues lane for lane into one
  // edge D through internal lanes that run straight (netconvert's junction radius trims both
  // roads), and any other edge into it is an acceleration lane beside T's lane 0 whose lanes all
  // end in D. T and D then meet half way along the internal lanes (`next`); an acceleration lane
  // runs on to that point and becomes a lane link beside T/0, its cars changing lanes before it
  // ends. This gives the acceleration lanes export-sumo writes, and SUMO's lane-for-lane joins,
  // back as interplay has them.
  bool through_junction(const std::string& node, const std::vector<Movement>& moves) {
    std::set<std::string> outs;
    std::map<std::string, std::vector<const Movement*>> by_in;
    for (const Movement& m : moves) {
      outs.insert(m.c->to);
      by_in[m.c->from].push_back(&m);
    }
    if (outs.size() != 1) return false;
    SumoEdge& d = edges_.at(*outs.begin());
    const std::string* through = nullptr;
    for (const auto& [in, ms] : by_in) {
      const SumoEdge& t = edges_.at(in);
      if (t.car_lanes.size() != d.car_lanes.size() || ms.size() != t.car_lanes.size()) continue;
      bool straight = true;
      for (const Movement* m : ms) {
        const auto& fs = t.lanes[static_cast<std::size_t>(m->c->from_lane)].shape;
        const auto& ts = d.lanes[static_cast<std::size_t>(m->c->to_lane)].shape;
        straight = straight && road_lane(t, m->c->from_lane) == road_lane(d, m->c->to_lane) && length(m->shape) <= 30.0 &&
                   std::abs(wrap_angle(heading_at_end(fs) - heading_at_start(ts))) <= 2.0 * kJoinHeading_rad;
        for (std::size_t i = 1; straight && i < m->shape.size(); ++i) {
          const Vec2 dd = m->shape[i] - m->shape[i - 1];
          if (norm(dd) > 1e-6) straight = std::abs(wrap_angle(std::atan2(dd.y, dd.x) - heading_at_end(fs))) <= 2.0 * kJoinHeading_rad;
        }
      }
      if (straight) {
        if (through) return false;  // two candidates: a real junction
        through = &in;
      }
    }
    if (!through) return false;
    SumoEdge& t = edges_.at(*through);
    const SumoLane& t0 = t.lanes[static_cast<std::size_t>(t.car_lanes.front())];
    const Vec2 t_end = t0.shape.back();
    const double th = heading_at_end(t0.shape);
    const Vec2 along = unit_from_heading(th);
    // The others must be acceleration lanes: parallel, right beside T/0, ending where it ends.
    std::vector<std::string> accel;
    for (const auto& [in, ms] : by_in) {
      if (in == *through) continue;
      const SumoEdge& a = edges_.at(in);
      const SumoLane& top = a.lanes[static_cast<std::size_t>(a.car_lanes.back())];
      const Vec2 rel = top.shape.back() - t_end;
      const double lateral = cross(along, rel), ahead = dot(along, rel);
      if (std::abs(wrap_angle(heading_at_end(top.shape) - th)) > 0.09 || std::abs(ahead) > 2.0 ||
          std::abs(-lateral - 0.5 * (top.width + t0.width)) > 0.3)
        return false;
      accel.push_back(in);
    }
    // T and D meet half way along each internal lane.
    for (const Movement* m : by_in.at(*through)) {
      auto& fs = t.lanes[static_cast<std::size_t>(m->c->from_lane)].shape;
      auto& ts = d.lanes[static_cast<std::size_t>(m->c->to_lane)].shape;
      const auto [first, second] = halves(m->shape);
      append(fs, first);
      std::vector<Vec2> joined = second;
      append(joined, ts);
      ts = joined;
    }
    t.next = d.road;
    ++out_.continuations;
    const Vec2 meet = t.lanes[static_cast<std::size_t>(t.car_lanes.front())].shape.back();
    for (const std::string& in : accel) {
      SumoEdge& a = edges_.at(in);
      for (int k : a.car_lanes) {
        auto& sh = a.lanes[static_cast<std::size_t>(k)].shape;
        const double extra = dot(along, meet - sh.back());
        if (extra > 1e-3) sh.push_back(sh.back() + along * extra);
      }
      lane_links_.push_back({a.road + "/" + std::to_string(a.car_lanes.size() - 1), t.road + "/0"});
      out_.notes.push_back("edge \"" + in + "\" is an acceleration lane beside " + t.road + "/0 (SUMO merges it at junction \"" + node +
                           "\"): a lane link, its cars change lanes before it ends");
    }
    return true;
  }

  std::string lane_ref(const std::string& edge, int sumo_lane) const {
    const SumoEdge& e = edges_.at(edge);
    return e.road + "/" + std::to_string(road_lane(e, sumo_lane));
  }

  // "road/lane" or SUMO's lane id -> (edge, SUMO lane index); throws naming the option.
  std::pair<std::string, int> find_lane(const std::string& what, const std::string& option) const {
    const auto lt = lane_edge_.find(what);
    if (lt != lane_edge_.end() && edges_.at(lt->second.first).function == "normal") {
      const SumoEdge& e = edges_.at(lt->second.first);
      if (road_lane(e, lt->second.second) >= 0) return lt->second;
    }
    const auto slash = what.rfind('/');
    if (slash != std::string::npos)
      for (const std::string& id : roads_) {
        const SumoEdge& e = edges_.at(id);
        if (e.road == what.substr(0, slash))
          for (std::size_t k = 0; k < e.car_lanes.size(); ++k)
            if (std::to_string(k) == what.substr(slash + 1)) return {id, e.car_lanes[k]};
      }
    throw ConfigError({o_.net_file, 0, ""}, option + " " + what + ": no car lane of that name (expected road/lane or SUMO's EDGE_INDEX, e.g. " +
                                                 edges_.at(roads_.front()).road + "/0 or " + edges_.at(roads_.front()).lanes.front().id + ")");
  }

  void read_routes(const XmlElement& root) {
    const std::string& file = o_.routes_file;
    if (root.name != "routes") fail(root.line, "expected SUMO routes (<routes>), got <" + root.name + ">", file);
    std::map<std::string, std::vector<std::string>> routes;
    const auto edge_list = [&](const XmlElement& e, const std::string& attr) {
      std::vector<std::string> v;
      std::istringstream in(need(e, attr, file));
      std::string x;
      while (in >> x) v.push_back(x);
      return v;
    };
    int vehicles = 0;
    std::set<std::string> flow_ids;
    for (const XmlElement& e : root.children) {
      if (e.name == "route" && e.attr("id")) routes[*e.attr("id")] = edge_list(e, "edges");
      if (e.name == "vehicle" || e.name == "trip" || e.name == "person") ++vehicles;
      if (e.name != "flow") continue;
      const std::string id = need(e, "id", file);
      std::vector<std::string> edges;
      if (const auto r = e.attr("route")) {
        if (!routes.count(*r)) fail(e.line, "<flow id=\"" + id + "\"> route=\"" + *r + "\": no <route> of that id before it", file);
        edges = routes[*r];
      } else if (e.attr("from") && e.attr("to")) {
        edges = {*e.attr("from"), *e.attr("to")};
      } else {
        for (const XmlElement& c : e.children)
          if (c.name == "route") edges = edge_list(c, "edges");
      }
      if (edges.empty()) fail(e.line, "<flow id=\"" + id + "\">: expected a route (route=, from= and to=, or a <route> inside)", file);
      for (const std::string& ed : {edges.front(), edges.back()}) {
        const auto it = edges_.find(ed);
        if (it == edges_.end() || it->second.road.empty())
          fail(e.line, "<flow id=\"" + id + "\">: edge \"" + ed + "\" is not a road of the network (no such edge, or no lane for cars)", file);
      }
      const double begin = number(e, "begin", 0.0, 0.0, 1e7, file);
      double vph = 0.0;
      std::string spacing = "even";
      if (e.attr("vehsPerHour")) vph = number(e, "vehsPerHour", 0, 0.001, 1e5, file);
      else if (e.attr("perHour")) vph = number(e, "perHour", 0, 0.001, 1e5, file);
      else if (e.attr("period")) {
        const std::string p = *e.attr("period");
        if (p.rfind("exp(", 0) == 0) fail(e.line, "<flow id=\"" + id + "\"> period=\"" + p + "\": expected a number (use probability= for random arrivals)", file);
        vph = 3600.0 / number(e, "period", 1, 0.01, 1e7, file);
      } else if (e.attr("probability")) {
        vph = 3600.0 * number(e, "probability", 0, 1e-6, 1.0, file);
        spacing = "random";
      } else if (e.attr("number")) {
        const double end = number(e, "end", 3600.0, 0.0, 1e7, file);
        if (end <= begin) fail(e.line, "<flow id=\"" + id + "\"> number=: expected end > begin", file);
        vph = number(e, "number", 0, 1, 1e7, file) * 3600.0 / (end - begin);
      } else {
        fail(e.line, "<flow id=\"" + id + "\">: expected vehsPerHour, perHour, period, probability or number", file);
      }
      const SumoEdge& fe = edges_.at(edges.front());
      const SumoEdge& te = edges_.at(edges.back());
      const auto lane_attr = [&](const char* key, const SumoEdge& ed) {
        const std::string v = e.attr(key).value_or("");
        if (!v.empty() && std::all_of(v.begin(), v.end(), [](char c) { return c >= '0' && c <= '9'; }) && v.size() < 3) {
          const int k = road_lane(ed, std::stoi(v));
          if (k < 0) fail(e.line, "<flow id=\"" + id + "\"> " + key + "=\"" + v + "\": edge \"" + ed.id + "\" has no car lane " + v, file);
          return k;
        }
        if (!v.empty()) out_.notes.push_back("flow \"" + id + "\": " + key + "=\"" + v + "\" taken as lane 0 (interplay's flows enter and leave on one lane)");
        return 0;
      };
      Flow f{id, fe.road + "/" + std::to_string(lane_attr("departLane", fe)), te.road + "/" + std::to_string(lane_attr("arrivalLane", te)), vph,
             spacing, begin};
      if (!flow_ids.insert(id).second) fail(e.line, "flow id \"" + id + "\" given twice", file);
      if (edges.size() > 2) out_.notes.push_back("flow \"" + id + "\": interplay routes it by the shortest lane path from " + f.from + " to " + f.to);
      flows_.push_back(f);
    }
    if (vehicles) out_.notes.push_back(std::to_string(vehicles) + " single vehicles, trips or persons in the routes left out (interplay's traffic is flows)");
    if (flows_.empty()) out_.notes.push_back(file + ": no <flow> found: the scenario has no traffic");
  }

  void write() {
    std::ostringstream y;
    y << "# Imported from " << o_.net_file << (o_.routes_file.empty() ? "" : " and " + o_.routes_file)
      << " by interplay import-sumo (docs/import-sumo.md).\n";
    y << "name: " << quote(o_.name) << "\n";
    y << "description: " << quote("imported from the SUMO network " + o_.net_file) << "\n\nnetwork:\n  roads:\n";
    for (const std::string& id : roads_) {
      const SumoEdge& e = edges_.at(id);
      const SumoLane& l0 = e.lanes[static_cast<std::size_t>(e.car_lanes.front())];
      const auto& s = l0.shape;
      y << "    - id: " << quote(e.road) << "\n      start: {x: " << num(s[0].x) << ", y: " << num(s[0].y) << "}\n";
      y << "      heading_deg: " << num(rad_to_deg(heading_at_start(s))) << "\n      lanes: " << e.car_lanes.size() << "\n";
      std::ostringstream w, v;
      bool change = true;
      for (std::size_t k = 0; k < e.car_lanes.size(); ++k) {
        const SumoLane& l = e.lanes[static_cast<std::size_t>(e.car_lanes[k])];
        w << (k ? ", " : "") << num(l.width);
        v << (k ? ", " : "") << num(l.speed);
        if (k + 1 < e.car_lanes.size()) change = change && l.change_left;
        if (k > 0) change = change && l.change_right;
      }
      y << "      lane_widths_m: [" << w.str() << "]\n      speed_limits_mps: [" << v.str() << "]\n";
      check_parallel(e);
      if (!change && e.car_lanes.size() > 1) y << "      lane_change: false\n";
      y << "      segments:\n        - polyline: [";
      for (std::size_t i = 1; i < s.size(); ++i) y << (i > 1 ? ", " : "") << "[" << num(s[i].x) << ", " << num(s[i].y) << "]";
      y << "]\n";
      if (!e.next.empty()) y << "      next: " << quote(e.next) << "\n";
      ++out_.roads;
    }
    if (!lane_links_.empty()) {
      y << "  lane_links:\n";
      for (const auto& [lane, left] : lane_links_) y << "    - {lane: " << quote(lane) << ", left: " << quote(left) << ", change_allowed: true}\n";
    }
    if (!junction_order_.empty()) y << "  junctions:\n";
    for (const std::string& node : junction_order_) {
      const auto& moves = by_node_.at(node);
      const bool zipper = junctions_.count(node) && junctions_.at(node).type == "zipper";
      std::set<std::string> major;
      double speed[3] = {1e9, 1e9, 1e9};  // straight, left, right: the slowest internal lane of each
      for (const Movement& m : moves) {
        if (m.c->state == "M" && !zipper) major.insert(edges_.at(m.c->from).road);
        const auto& fs = edges_.at(m.c->from).lanes[static_cast<std::size_t>(m.c->from_lane)].shape;
        const auto& ts = edges_.at(m.c->to).lanes[static_cast<std::size_t>(m.c->to_lane)].shape;
        const double turn = wrap_angle(heading_at_start(ts) - heading_at_end(fs));
        const int k = std::abs(turn) < kTurn_rad ? 0 : turn > 0 ? 1 : 2;
        speed[k] = std::min(speed[k], m.speed);
      }
      y << "    - id: " << quote(node) << "\n";
      if (!major.empty()) {
        y << "      major_roads: [";
        bool first = true;
        for (const std::string& r : major) {
          y << (first ? "" : ", ") << quote(r);
          first = false;
        }
        y << "]\n";
      }
      y << "      speed_limits: {straight_mps: " << num(speed[0] < 1e9 ? speed[0] : 13.89) << ", left_mps: " << num(speed[1] < 1e9 ? speed[1] : 8.67)
        << ", right_mps: " << num(speed[2] < 1e9 ? speed[2] : 6.51) << "}\n      connections:\n";
      for (const Movement& m : moves) {
        y << "        - {from: " << quote(lane_ref(m.c->from, m.c->from_lane)) << ", to: " << quote(lane_ref(m.c->to, m.c->to_lane)) << ", shape: [";
        for (std::size_t i = 0; i < m.shape.size(); ++i) y << (i ? ", " : "") << "[" << num(m.shape[i].x) << ", " << num(m.shape[i].y) << "]";
        y << "]}\n";
        ++out_.connections;
      }
      ++out_.junctions;
    }
    if (!flows_.empty()) {
      y << "\ntraffic:\n  flows:\n";
      for (const Flow& f : flows_) {
        y << "    - {id: " << quote(f.id) << ", from: " << quote(f.from) << ", to: " << quote(f.to) << ", rate_vph: " << num(f.vph)
          << ", spacing: " << f.spacing << ", begin_s: " << num(f.begin) << "}\n";
        ++out_.flows;
      }
    }
    write_ego(y);
    out_.yaml = y.str();
  }

  static double distance_to(const std::vector<Vec2>& line, Vec2 p) {
    double best = 1e300;
    for (std::size_t i = 1; i < line.size(); ++i) {
      const Vec2 a = line[i - 1], d = line[i] - a;
      const double len2 = dot(d, d);
      const double t = len2 > 0 ? std::clamp(dot(p - a, d) / len2, 0.0, 1.0) : 0.0;
      best = std::min(best, distance(p, a + d * t));
    }
    return best;
  }

  // interplay offsets the road's lanes from lane 0's shape; where SUMO's own lane shapes are not
  // parallel to it (lanes that fan out, custom shapes) the import moves them: say by how much.
  void check_parallel(const SumoEdge& e) {
    const auto& l0 = e.lanes[static_cast<std::size_t>(e.car_lanes.front())];
    double offset = 0.0, worst = 0.0;
    int at = 0;
    for (std::size_t k = 1; k < e.car_lanes.size(); ++k) {
      const auto& prev = e.lanes[static_cast<std::size_t>(e.car_lanes[k - 1])];
      const auto& l = e.lanes[static_cast<std::size_t>(e.car_lanes[k])];
      offset += 0.5 * (prev.width + l.width);
      for (std::size_t i = 1; i + 1 < l.shape.size(); ++i) {  // the ends lie on the cut, away from lane 0's
        const double off = std::abs(distance_to(l0.shape, l.shape[i]) - offset);
        if (off > worst) {
          worst = off;
          at = static_cast<int>(k);
        }
      }
    }
    if (worst > 0.05)
      out_.notes.push_back("edge \"" + e.id + "\": lane " + std::to_string(at) + " lies up to " + num(worst) +
                           " m from where interplay's offset of lane 0 puts it (SUMO's lane shapes are not parallel there)");
  }

  void write_ego(std::ostringstream& y) {
    if (o_.ego_from.empty() || o_.ego_to.empty()) {
      // Where routes can begin (lanes nothing leads into) and end (lanes that lead nowhere).
      std::set<std::string> has_in, has_out;
      for (const SumoEdge* e : road_edges()) {
        if (!e->next.empty()) {
          has_out.insert(e->road);
          has_in.insert(e->next);
        }
      }
      for (const auto& [node, moves] : by_node_)
        for (const Movement& m : moves) {
          has_out.insert(edges_.at(m.c->from).road);
          has_in.insert(edges_.at(m.c->to).road);
        }
      std::string starts, ends;
      int ns = 0, ne = 0;
      for (const SumoEdge* e : road_edges()) {
        if (!has_in.count(e->road) && ns++ < 8) starts += (starts.empty() ? "" : ", ") + e->road + "/0";
        if (!has_out.count(e->road) && ne++ < 8) ends += (ends.empty() ? "" : ", ") + e->road + "/0";
      }
      throw ConfigError({o_.net_file, 0, ""}, std::string("the scenario needs the ego's start and goal: give ") +
                                                  (o_.ego_from.empty() ? "--ego-from LANE" : "") +
                                                  (o_.ego_from.empty() && o_.ego_to.empty() ? " and " : "") +
                                                  (o_.ego_to.empty() ? "--ego-to LANE" : "") +
                                                  " (road/lane or SUMO's EDGE_INDEX); lanes where routes begin: " + (starts.empty() ? "none" : starts) +
                                                  "; where they end: " + (ends.empty() ? "none" : ends));
    }
    const auto [fe, fl] = find_lane(o_.ego_from, "--ego-from");
    const auto [te, tl] = find_lane(o_.ego_to, "--ego-to");
    const SumoLane& a = edges_.at(fe).lanes[static_cast<std::size_t>(fl)];
    const SumoLane& b = edges_.at(te).lanes[static_cast<std::size_t>(tl)];
    // The start 5 m into its lane (its middle when shorter than 10 m); the goal 10 m before the end
    // of its lane (its middle when shorter than 20 m): at 14 m/s a step is 1.4 m, and an ego that
    // must reach the very end of a lane that goes on may already be turning into what follows.
    const auto point_at = [](const std::vector<Vec2>& shape, double at) {
      Vec2 p = shape.front();
      double h = heading_at_start(shape);
      for (std::size_t i = 1; i < shape.size(); ++i) {
        const double seg = distance(shape[i - 1], shape[i]);
        const Vec2 d = shape[i] - shape[i - 1];
        h = std::atan2(d.y, d.x);
        if (at <= seg) {
          p = shape[i - 1] + d * (seg > 0 ? at / seg : 0.0);
          break;
        }
        p = shape[i];
        at -= seg;
      }
      return std::pair{p, h};
    };
    const auto [p, h] = point_at(a.shape, std::min(5.0, 0.5 * length(a.shape)));
    const double lb = length(b.shape);
    const Vec2 goal = point_at(b.shape, std::max(lb - 10.0, 0.5 * lb)).first;
    y << "\nego:\n  start: {x: " << num(p.x) << ", y: " << num(p.y) << "}\n  heading_deg: " << num(rad_to_deg(h)) << "\n  speed_mps: "
      << num(std::min(a.speed, 13.89)) << "\n  goal: {x: " << num(goal.x) << ", y: " << num(goal.y) << "}\n  goal_radius_m: 2.0\n";
  }

  std::vector<const SumoEdge*> road_edges() const {
    std::vector<const SumoEdge*> v;
    for (const std::string& id : roads_) v.push_back(&edges_.at(id));
    return v;
  }

  struct Flow {
    std::string id, from, to;
    double vph = 0.0;
    std::string spacing;
    double begin = 0.0;
  };

  const SumoImportOptions& o_;
  SumoImport out_;
  std::map<std::string, SumoEdge> edges_;
  std::vector<std::string> order_, roads_, junction_order_;
  std::map<std::string, std::pair<std::string, int>> lane_edge_;
  std::map<std::string, SumoJunction> junctions_;
  std::vector<SumoConnection> connections_;
  std::map<std::string, std::vector<Movement>> by_node_;
  std::map<std::string, int> left_out_;
  std::vector<Flow> flows_;
  std::vector<std::pair<std::string, std::string>> lane_links_;  // (lane, its left neighbour)
};

}  // namespace

SumoImport import_sumo(const std::string& net_text, const std::string* routes_text, const SumoImportOptions& options) {
  return Importer(options).run(net_text, routes_text);
}

}  // namespace interplay::sim
