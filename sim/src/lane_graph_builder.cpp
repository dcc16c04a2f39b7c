#include "lane_graph_builder.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "interplay/sim/config_error.hpp"

namespace interplay::sim {

namespace {

constexpr double kJoinTolerance_m = 0.01;     // road ends must meet to the centimetre
constexpr double kJoinHeadingTolerance = deg_to_rad(1.0);
constexpr double kConnectorSpacing_m = 0.5;   // vertex spacing of junction connectors (sagitta < 6 mm)
constexpr double kConflictClearance_m = 2.0;  // two cars on lane centres closer than this touch
constexpr double kRangeStep_m = 0.1;          // resolution of conflict s-ranges

struct RoadLanes {
  const RoadSpec* spec = nullptr;
  std::vector<LaneId> lanes;  // index 0 = rightmost
};

// Vertices a segment adds to its road's reference line (and to each of its lanes).
double segment_steps(const SegmentSpec& seg, double max_offset_m, double spacing_m, double sagitta_m) {
  if (seg.kind == SegmentSpec::Kind::kStraight) return std::max(1.0, std::ceil(seg.length_m / 5.0));
  // A polyline's vertices are kept as given (a SUMO shape's), one step each.
  if (seg.kind == SegmentSpec::Kind::kPolyline) return static_cast<double>(seg.points.size());
  // The widest lane radius bounds the chord deviation; the smallest bounds the spacing.
  const double r_max = seg.radius_m + max_offset_m;
  const double dtheta_sag = 2.0 * std::acos(std::max(-1.0, 1.0 - sagitta_m / r_max));
  const double dtheta = std::min(spacing_m / r_max, dtheta_sag);
  return std::max(2.0, std::ceil(std::abs(seg.angle_rad) / dtheta));
}

// A reference-line vertex: its pose and, at a polyline's corner, the mitre factor 1 / cos(turn / 2)
// by which a lane's offset along the bisector grows so that the lane stays parallel to both legs.
struct RefPose {
  Vec2 position;
  double heading_rad = 0.0;
  double mitre = 1.0;
};

constexpr double kMaxCorner_rad = 1.5707963267948966;  // a polyline turns at most 90 deg at a vertex

// A polyline segment's vertices, appended to `poses` from its current end.
void append_polyline(const RoadSpec& road, const SegmentSpec& seg, std::vector<RefPose>& poses) {
  for (std::size_t i = 0; i < seg.points.size(); ++i) {
    RefPose& last = poses.back();
    const Vec2 leg = seg.points[i] - last.position;
    const double len = norm(leg);
    if (len < 1e-3) {
      std::ostringstream m;
      m << "polyline point " << i << " (" << seg.points[i].x << ", " << seg.points[i].y
        << ") is within 1 mm of the point before it: expected distinct points";
      throw ConfigError(seg.where, m.str());
    }
    const double h = std::atan2(leg.y, leg.x);
    const double turn = wrap_angle(h - last.heading_rad);
    if (poses.size() == 1 && &seg == &road.segments.front()) {
      // The road's first vertex: heading_deg must agree with the first leg.
      if (std::abs(turn) > deg_to_rad(1.0)) {
        std::ostringstream m;
        m.precision(3);
        m << std::fixed << "the road's heading_deg is " << rad_to_deg(road.heading_rad) << " but its polyline's first leg heads "
          << rad_to_deg(h) << " deg: expected them within 1 deg";
        throw ConfigError(seg.where, m.str());
      }
      last.heading_rad = h;
    } else if (std::abs(turn) > 1e-12) {
      if (std::abs(turn) > kMaxCorner_rad) {
        std::ostringstream m;
        m.precision(1);
        m << std::fixed << "polyline point " << i << " (" << seg.points[i].x << ", " << seg.points[i].y << ") turns the line by "
          << rad_to_deg(turn) << " deg at the vertex before it: expected at most 90 deg";
        throw ConfigError(seg.where, m.str());
      }
      last.heading_rad = last.heading_rad + 0.5 * turn;
      last.mitre = 1.0 / std::cos(0.5 * turn);
    }
    poses.push_back({seg.points[i], h, 1.0});
  }
}

// Reference-line poses of a road: exact samples of its straight/arc chain, a polyline's vertices.
std::vector<RefPose> sample_reference(const RoadSpec& road, double max_offset_m, double spacing_m,
                                      double sagitta_m) {
  std::vector<RefPose> poses{{road.start, road.heading_rad, 1.0}};
  for (const SegmentSpec& seg : road.segments) {
    const RefPose cur = poses.back();
    if (seg.kind == SegmentSpec::Kind::kPolyline) {
      append_polyline(road, seg, poses);
      continue;
    }
    const int n = static_cast<int>(segment_steps(seg, max_offset_m, spacing_m, sagitta_m));
    if (seg.kind == SegmentSpec::Kind::kStraight) {
      const Vec2 dir = unit_from_heading(cur.heading_rad);
      for (int i = 1; i <= n; ++i) poses.push_back({cur.position + dir * (seg.length_m * i / n), cur.heading_rad, 1.0});
    } else {
      const double sign = seg.angle_rad > 0 ? 1.0 : -1.0;
      const Vec2 centre = cur.position + left_normal(unit_from_heading(cur.heading_rad)) * (sign * seg.radius_m);
      for (int i = 1; i <= n; ++i) {
        const double h = cur.heading_rad + seg.angle_rad * i / n;
        const Vec2 p = centre - left_normal(unit_from_heading(h)) * (sign * seg.radius_m);
        poses.push_back({p, h, 1.0});
      }
    }
  }
  return poses;
}

std::vector<Vec2> offset_points(const std::vector<RefPose>& poses, double offset_m) {
  std::vector<Vec2> pts;
  pts.reserve(poses.size());
  for (const RefPose& p : poses) pts.push_back(p.position + left_normal(unit_from_heading(p.heading_rad)) * (offset_m * p.mitre));
  return pts;
}

std::vector<Vec2> sample_curve(int n, auto&& at) {
  std::vector<Vec2> pts;
  for (int i = 0; i <= n; ++i) pts.push_back(at(static_cast<double>(i) / n));
  return pts;
}

// A connector from the end pose of one lane to the start pose of another. Like SUMO's internal
// lanes: a quadratic Bezier whose middle control point is where the two tangents meet; a straight
// line when they are collinear; a cubic Bezier when the tangents are parallel or meet behind.
std::vector<Vec2> connector_shape(const Pose2& a, const Pose2& b) {
  const Vec2 ta = unit_from_heading(a.heading_rad), tb = unit_from_heading(b.heading_rad);
  const Vec2 chord = b.position - a.position;
  const double len = norm(chord);
  const int n = std::max(4, static_cast<int>(std::ceil(1.3 * len / kConnectorSpacing_m)));
  const double denom = cross(ta, tb);
  if (std::abs(denom) > 1e-6) {
    const double ua = cross(chord, tb) / denom;  // a + ua ta = b - ub tb
    const double ub = -cross(chord, ta) / denom;
    if (ua > 0.0 && ub > 0.0) {
      const Vec2 c = a.position + ta * ua;
      return sample_curve(n, [&](double t) {
        return a.position * ((1 - t) * (1 - t)) + c * (2 * (1 - t) * t) + b.position * (t * t);
      });
    }
  }
  if (std::abs(cross(ta, chord)) < 1e-3 && dot(ta, tb) > 0.999 && dot(ta, chord) > 0) {
    return sample_curve(std::max(1, static_cast<int>(std::ceil(len / 5.0))),
                        [&](double t) { return a.position + chord * t; });
  }
  const Vec2 c1 = a.position + ta * (len / 3.0), c2 = b.position - tb * (len / 3.0);
  return sample_curve(n, [&](double t) {
    const double u = 1 - t;
    return a.position * (u * u * u) + c1 * (3 * u * u * t) + c2 * (3 * u * t * t) + b.position * (t * t * t);
  });
}

double point_segment_distance(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 e = b - a;
  const double t = std::clamp(dot(p - a, e) / dot(e, e), 0.0, 1.0);
  return distance(p, a + e * t);
}

double point_polyline_distance(Vec2 p, const Polyline& line) {
  double best = 1e300;
  const auto& pts = line.points();
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) best = std::min(best, point_segment_distance(p, pts[i], pts[i + 1]));
  return best;
}

bool segments_cross(Vec2 a0, Vec2 a1, Vec2 b0, Vec2 b1) {
  const double d1 = cross(a1 - a0, b0 - a0), d2 = cross(a1 - a0, b1 - a0);
  const double d3 = cross(b1 - b0, a0 - b0), d4 = cross(b1 - b0, a1 - b0);
  return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0)) && d1 != 0 && d2 != 0 && d3 != 0 && d4 != 0;
}

bool polylines_cross(const Polyline& a, const Polyline& b) {
  const auto &pa = a.points(), &pb = b.points();
  for (std::size_t i = 0; i + 1 < pa.size(); ++i)
    for (std::size_t j = 0; j + 1 < pb.size(); ++j)
      if (segments_cross(pa[i], pa[i + 1], pb[j], pb[j + 1])) return true;
  return false;
}

// The s range on `a` where it comes within `threshold` of `b`'s centre line.
std::pair<double, double> close_range(const Polyline& a, const Polyline& b, double threshold) {
  double lo = -1.0, hi = -1.0;
  const int n = static_cast<int>(std::ceil(a.length_m() / kRangeStep_m));
  for (int i = 0; i <= n; ++i) {
    const double s = a.length_m() * i / n;
    if (point_polyline_distance(a.position(s), b) < threshold) {
      if (lo < 0) lo = s;
      hi = s;
    }
  }
  return {std::max(0.0, lo), std::max(0.0, hi)};
}

// Who goes first: the higher rank; at equal rank a left turn yields to a straight or right movement.
LaneId priority_of(const Lane& a, const Lane& b) {
  if (a.rank != b.rank) return a.rank > b.rank ? a.id : b.id;
  const bool a_left = a.turn == Turn::kLeft, b_left = b.turn == Turn::kLeft;
  if (a_left != b_left) return a_left ? b.id : a.id;
  return kNoLane;
}

class Builder {
 public:
  explicit Builder(const NetworkSpec& spec) : spec_(spec) {}

  LaneGraph build() {
    build_roads();
    link_roads();
    link_lane_pairs();
    check_road_overlaps();
    build_junctions();
    check_extent();
    return LaneGraph(std::move(lanes_), std::move(conflicts_));
  }

 private:
  LaneId resolve(const std::string& ref, const SourceRef& where) const {
    const auto slash = ref.rfind('/');
    if (slash == std::string::npos || slash == 0 || slash + 1 == ref.size())
      throw ConfigError(where, "expected a lane reference \"road/lane\", got \"" + ref + "\"");
    const std::string road = ref.substr(0, slash);
    const auto it = roads_.find(road);
    if (it == roads_.end()) throw ConfigError(where, "lane \"" + ref + "\" refers to unknown road \"" + road + "\"");
    int index = -1;
    try {
      std::size_t used = 0;
      index = std::stoi(ref.substr(slash + 1), &used);
      if (used != ref.size() - slash - 1) index = -1;
    } catch (const std::exception&) {
      index = -1;
    }
    const int count = static_cast<int>(it->second.lanes.size());
    if (index < 0 || index >= count) {
      std::ostringstream m;
      m << "lane \"" << ref << "\" does not exist: road \"" << road << "\" has lanes 0.." << count - 1;
      throw ConfigError(where, m.str());
    }
    return it->second.lanes[static_cast<std::size_t>(index)];
  }

  void build_roads() {
    for (const RoadSpec& road : spec_.roads) {
      if (roads_.count(road.id)) throw ConfigError(road.where, "duplicate road id \"" + road.id + "\"");
      std::vector<double> offsets{0.0};
      for (std::size_t k = 1; k < road.lane_widths_m.size(); ++k)
        offsets.push_back(offsets.back() + 0.5 * (road.lane_widths_m[k - 1] + road.lane_widths_m[k]));
      const double max_offset = offsets.back() + 0.5 * road.lane_widths_m.back();
      const double min_offset = -0.5 * road.lane_widths_m.front();
      for (const SegmentSpec& seg : road.segments) {
        if (seg.kind != SegmentSpec::Kind::kArc) continue;
        // The inner edge of the innermost lane must keep a positive radius.
        const double inner = seg.angle_rad > 0 ? max_offset : -min_offset;
        if (seg.radius_m <= inner + 0.5) {
          std::ostringstream m;
          m << "arc radius " << seg.radius_m << " m is too tight for the road's width: expected > " << inner + 0.5;
          throw ConfigError(seg.where, m.str());
        }
      }
      // The size limit is checked before anything is sampled: a file may ask for any length.
      double steps = 1.0;
      for (const SegmentSpec& seg : road.segments)
        steps += segment_steps(seg, std::max(max_offset, -min_offset), spec_.sample_spacing_m, spec_.sagitta_tolerance_m);
      vertices_ += steps * static_cast<double>(road.lane_widths_m.size());
      if (vertices_ > kMaxVertices) {
        std::ostringstream m;
        m << "with road \"" << road.id << "\" the network's lanes need more than " << static_cast<long>(kMaxVertices)
          << " centre-line vertices (interplay's network size limit): expected shorter roads, fewer lanes or a larger "
             "network.sample_spacing_m";
        throw ConfigError(road.where, m.str());
      }
      const auto poses = sample_reference(road, std::max(max_offset, -min_offset), spec_.sample_spacing_m,
                                          spec_.sagitta_tolerance_m);
      RoadLanes rl{&road, {}};
      for (std::size_t k = 0; k < road.lane_widths_m.size(); ++k) {
        Lane lane;
        lane.id = static_cast<LaneId>(lanes_.size());
        lane.name = road.id + "/" + std::to_string(k);
        try {
          lane.centre = Polyline(offset_points(poses, offsets[k]), poses.front().heading_rad, poses.back().heading_rad);
        } catch (const std::invalid_argument& e) {
          throw ConfigError(road.where, "lane " + std::to_string(k) + " of road \"" + road.id + "\" cannot be built (" + e.what() +
                                            "): expected its segments and lane widths to give a line that does not fold back");
        }
        lane.width_m = road.lane_widths_m[k];
        lane.speed_limit_mps = road.speed_limits_mps[k];
        lane.road = road.id;
        lane.index_on_road = static_cast<int>(k);
        rl.lanes.push_back(lane.id);
        lanes_.push_back(std::move(lane));
      }
      for (std::size_t k = 0; k < rl.lanes.size(); ++k) {
        Lane& lane = lanes_[static_cast<std::size_t>(rl.lanes[k])];
        if (k > 0) {
          lane.right = rl.lanes[k - 1];
          lane.change_right_allowed = road.lane_change_allowed;
        }
        if (k + 1 < rl.lanes.size()) {
          lane.left = rl.lanes[k + 1];
          lane.change_left_allowed = road.lane_change_allowed;
        }
      }
      roads_.emplace(road.id, std::move(rl));
    }
  }

  // A connection's given shape with its ends on the lanes' ends: they must be within 20 cm
  // (SUMO writes shapes to the centimetre), interior points are kept.
  static std::vector<Vec2> given_shape(const ConnectionSpec& c, const Pose2& a, const Pose2& b) {
    for (const auto& [end, lane_end, what] : {std::tuple{c.shape.front(), a.position, "starts"}, std::tuple{c.shape.back(), b.position, "ends"}})
      if (distance(end, lane_end) > 0.2) {
        std::ostringstream m;
        m.precision(3);
        m << std::fixed << "the connection's shape " << what << " at (" << end.x << ", " << end.y << "), " << distance(end, lane_end)
          << " m from " << (what[0] == 's' ? "the end of \"" + c.from : "the start of \"" + c.to) << "\" at (" << lane_end.x << ", "
          << lane_end.y << "): expected its ends within 0.2 m of the lanes' ends";
        throw ConfigError(c.where, m.str());
      }
    std::vector<Vec2> pts{a.position};
    for (std::size_t i = 1; i + 1 < c.shape.size(); ++i)
      if (distance(c.shape[i], pts.back()) > 1e-3 && distance(c.shape[i], b.position) > 1e-3) pts.push_back(c.shape[i]);
    pts.push_back(b.position);
    return pts;
  }

  void check_meet(const Lane& from, const Lane& to, const SourceRef& where) const {
    const Pose2 a = from.centre.pose(from.length_m());
    const Pose2 b = to.centre.pose(0.0);
    const double gap = distance(a.position, b.position);
    const double turn = std::abs(wrap_angle(a.heading_rad - b.heading_rad));
    if (gap > kJoinTolerance_m || turn > kJoinHeadingTolerance) {
      std::ostringstream m;
      m.precision(3);
      m << std::fixed << "lane \"" << from.name << "\" ends at (" << a.position.x << ", " << a.position.y
        << ") heading " << rad_to_deg(a.heading_rad) << " deg but \"" << to.name << "\" starts at (" << b.position.x
        << ", " << b.position.y << ") heading " << rad_to_deg(b.heading_rad)
        << " deg: expected them to meet within 1 cm and 1 deg";
      throw ConfigError(where, m.str());
    }
  }

  void link(LaneId from, LaneId to) {
    lanes_[static_cast<std::size_t>(from)].successors.push_back(to);
    lanes_[static_cast<std::size_t>(to)].predecessors.push_back(from);
  }

  void link_roads() {
    for (const RoadSpec& road : spec_.roads) {
      if (road.next.empty()) continue;
      const SourceRef& where = road.next_where;
      const auto it = roads_.find(road.next);
      if (it == roads_.end()) throw ConfigError(where, "unknown road \"" + road.next + "\"");
      const auto& a = roads_.at(road.id).lanes;
      const auto& b = it->second.lanes;
      if (a.size() != b.size()) {
        std::ostringstream m;
        m << "road \"" << road.id << "\" has " << a.size() << " lanes but its next road \"" << road.next << "\" has "
          << b.size() << ": expected equal lane counts (use a junction to change the lane count)";
        throw ConfigError(where, m.str());
      }
      for (std::size_t k = 0; k < a.size(); ++k) {
        check_meet(lanes_[static_cast<std::size_t>(a[k])], lanes_[static_cast<std::size_t>(b[k])], where);
        link(a[k], b[k]);
      }
    }
  }

  void link_lane_pairs() {
    for (const LaneLinkSpec& link_spec : spec_.lane_links) {
      const LaneId right = resolve(link_spec.lane, link_spec.where);
      const LaneId left = resolve(link_spec.left, link_spec.where);
      Lane& r = lanes_[static_cast<std::size_t>(right)];
      Lane& l = lanes_[static_cast<std::size_t>(left)];
      // Side by side: both ends of the right lane project onto the left lane at about one lane
      // width to its right and within its length.
      const double expected = 0.5 * (r.width_m + l.width_m);
      for (double s : {0.0, r.length_m()}) {
        const FrenetCoord f = l.centre.project(r.centre.position(s));
        if (std::abs(-f.d_m - expected) > 0.5 || f.s_m < -1.0 || f.s_m > l.length_m() + 1.0) {
          std::ostringstream m;
          m.precision(2);
          m << std::fixed << "lane \"" << r.name << "\" is not beside \"" << l.name << "\" (at s = " << s
            << " it is " << -f.d_m << " m to its right at s = " << f.s_m << "): expected about " << expected
            << " m along its whole length";
          throw ConfigError(link_spec.where, m.str());
        }
      }
      if (r.left != kNoLane || l.right != kNoLane)
        throw ConfigError(link_spec.where, "lane \"" + r.name + "\" or \"" + l.name + "\" already has that neighbour");
      r.left = left;
      l.right = right;
      r.change_left_allowed = l.change_right_allowed = link_spec.change_allowed;
    }
  }

  void build_junctions() {
    std::set<std::string> ids;
    for (const JunctionSpec& j : spec_.junctions) {
      if (!ids.insert(j.id).second) throw ConfigError(j.where, "duplicate junction id \"" + j.id + "\"");
      for (const std::string& major : j.major_roads)
        if (!roads_.count(major)) {
          SourceRef w = j.where;
          w.key_path += ".major_roads";
          throw ConfigError(w, "unknown road \"" + major + "\"");
        }
      std::vector<LaneId> connectors;
      std::set<std::pair<LaneId, LaneId>> seen;
      for (const ConnectionSpec& c : j.connections) {
        const LaneId from = resolve(c.from, c.where);
        const LaneId to = resolve(c.to, c.where);
        if (!seen.insert({from, to}).second) throw ConfigError(c.where, "duplicate connection " + c.from + " -> " + c.to);
        const Lane& fl = lanes_[static_cast<std::size_t>(from)];
        const Lane& tl = lanes_[static_cast<std::size_t>(to)];
        if (fl.road == tl.road) throw ConfigError(c.where, "a connection must join two different roads");
        const Pose2 a = fl.centre.pose(fl.length_m());
        const Pose2 b = tl.centre.pose(0.0);
        const double gap = distance(a.position, b.position);
        // A given shape (a SUMO internal lane) may be short: SUMO joins lanes through small junctions.
        if (gap > 200.0 || (c.shape.empty() && gap < 0.5)) {
          std::ostringstream m;
          m << "the end of \"" << c.from << "\" and the start of \"" << c.to << "\" are " << gap
            << " m apart: expected 0.5..200 m for a junction connector";
          throw ConfigError(c.where, m.str());
        }
        Lane lane;
        lane.id = static_cast<LaneId>(lanes_.size());
        lane.name = j.id + ":" + c.from + ">" + c.to;
        // The ends can face so that no smooth connector joins them (a road running into the
        // junction box, a "connection" back the way it came): say which connection, not the geometry.
        try {
          lane.centre = Polyline(c.shape.empty() ? connector_shape(a, b) : given_shape(c, a, b), a.heading_rad, b.heading_rad);
        } catch (const std::invalid_argument& e) {
          throw ConfigError(c.where, "no connector can join the end of \"" + c.from + "\" to the start of \"" + c.to +
                                         "\" (" + e.what() + "): expected the two lane ends facing into a junction box");
        }
        lane.width_m = fl.width_m;
        lane.junction = j.id;
        const double turn = wrap_angle(b.heading_rad - a.heading_rad);
        lane.turn = std::abs(turn) < j.turn_threshold_rad ? Turn::kStraight : (turn > 0 ? Turn::kLeft : Turn::kRight);
        lane.speed_limit_mps = lane.turn == Turn::kStraight ? j.straight_speed_mps
                               : lane.turn == Turn::kLeft   ? j.left_speed_mps
                                                            : j.right_speed_mps;
        const bool major = std::find(j.major_roads.begin(), j.major_roads.end(), fl.road) != j.major_roads.end();
        lane.rank = !major ? PriorityRank::kMinor
                           : (lane.turn == Turn::kLeft ? PriorityRank::kMajorLeft : PriorityRank::kMajor);
        lanes_.push_back(std::move(lane));
        link(from, lanes_.back().id);
        link(lanes_.back().id, to);
        connectors.push_back(lanes_.back().id);
      }
      add_conflicts(connectors);
    }
  }

  void add_conflicts(const std::vector<LaneId>& connectors) {
    for (std::size_t i = 0; i < connectors.size(); ++i)
      for (std::size_t k = i + 1; k < connectors.size(); ++k) {
        const Lane& a = lanes_[static_cast<std::size_t>(connectors[i])];
        const Lane& b = lanes_[static_cast<std::size_t>(connectors[k])];
        if (a.predecessors.front() == b.predecessors.front()) continue;  // diverging from one lane
        const LaneId ta = a.successors.front(), tb = b.successors.front();
        const Lane& target_a = lanes_[static_cast<std::size_t>(ta)];
        Conflict c;
        c.lane_a = a.id;
        c.lane_b = b.id;
        double threshold = kConflictClearance_m;
        if (ta == tb) {
          c.kind = Conflict::Kind::kMerging;
        } else if (polylines_cross(a.centre, b.centre)) {
          c.kind = Conflict::Kind::kCrossing;
        } else if ((target_a.left == tb || target_a.right == tb) && a.rank != b.rank) {
          // Entering a multi-lane priority road beside its through traffic: the entering car yields
          // to all of it, since priority cars may change lanes right after the junction.
          c.kind = Conflict::Kind::kAdjacentMerge;
          threshold = 0.5 * (a.width_m + b.width_m) + kConflictClearance_m;
        } else {
          continue;
        }
        std::tie(c.a_begin_m, c.a_end_m) = close_range(a.centre, b.centre, threshold);
        std::tie(c.b_begin_m, c.b_end_m) = close_range(b.centre, a.centre, threshold);
        c.priority = priority_of(a, b);
        conflicts_.push_back(c);
      }
  }

  // The lane graph's point queries use a uniform grid over the network's bounding box: its size
  // is bounded here, with a message, rather than by an allocation failure.
  void check_extent() const {
    Aabb box;
    for (const Lane& l : lanes_) box.expand(l.centre.bounds());
    const double w = box.max.x - box.min.x, h = box.max.y - box.min.y;
    if (w > kMaxExtent_m || h > kMaxExtent_m) {
      std::ostringstream m;
      m << "the roads span " << w << " m x " << h << " m: expected at most " << kMaxExtent_m
        << " m per side (interplay's network size limit)";
      throw ConfigError(spec_.where, m.str());
    }
  }

  // Roads may meet only end to end (`next`), side by side (`lane_links`) or through a junction.
  // Lanes that cross or lie on top of each other anywhere else would let cars drive through one
  // another with no rule saying who goes first, so such a network is an error, not a scenario.
  void check_road_overlaps() const {
    constexpr double kCell_m = 10.0;
    constexpr double kEnd_m = 2.0;  // contacts this close to an end of both lanes are joins
    struct Seg {
      LaneId lane;
      std::size_t i;
    };
    std::map<std::pair<std::int64_t, std::int64_t>, std::vector<Seg>> grid;  // ordered: the same report every time
    auto cell = [&](double v) { return static_cast<std::int64_t>(std::floor(v / kCell_m)); };
    for (const Lane& l : lanes_)
      for (std::size_t i = 0; i < l.centre.segment_count(); ++i) {
        const Aabb b = l.centre.segment_bounds(i).inflated(0.5 * l.width_m);
        for (auto y = cell(b.min.y); y <= cell(b.max.y); ++y)
          for (auto x = cell(b.min.x); x <= cell(b.max.x); ++x)
            grid[{y, x}].push_back({l.id, i});
      }
    auto near_end = [](const Lane& l, Vec2 p) {
      return distance(p, l.centre.points().front()) < kEnd_m || distance(p, l.centre.points().back()) < kEnd_m;
    };
    auto fail = [&](const Lane& a, const Lane& b, Vec2 p, const char* how) {
      std::ostringstream m;
      m.precision(1);
      m << std::fixed << "road \"" << a.road << "\" " << how;
      if (a.road != b.road) m << " road \"" << b.road << "\"";
      else m << (a.id == b.id ? " itself" : " itself (its lanes)");
      m << " at (" << p.x << ", " << p.y << ") without a junction: expected roads to meet only end to end (next), side by "
        << "side (lane_links) or through a junction";
      throw ConfigError(roads_.at(a.road).spec->where, m.str());
    };
    for (const auto& entry : grid) {
      const std::vector<Seg>& segs = entry.second;
      for (std::size_t u = 0; u < segs.size(); ++u)
        for (std::size_t v = u + 1; v < segs.size(); ++v) {
          const Lane& a = lanes_[static_cast<std::size_t>(segs[u].lane)];
          const Lane& b = lanes_[static_cast<std::size_t>(segs[v].lane)];
          const std::size_t i = segs[u].i, j = segs[v].i;
          if (a.id == b.id && (i == j || i + 1 == j || j + 1 == i)) continue;
          const Vec2 a0 = a.centre.points()[i], a1 = a.centre.points()[i + 1];
          const Vec2 b0 = b.centre.points()[j], b1 = b.centre.points()[j + 1];
          if (segments_cross(a0, a1, b0, b1)) {
            const double t = cross(b0 - a0, b1 - b0) / cross(a1 - a0, b1 - b0);
            const Vec2 p = a0 + (a1 - a0) * t;
            if (!(near_end(a, p) && near_end(b, p))) fail(a, b, p, "crosses");
          }
          // A lane's own vertices are near each other along its length; only distant parts count.
          if (a.id == b.id && std::abs(a.centre.s_at_vertex(i) - a.centre.s_at_vertex(j)) < 3.0 * a.width_m + 10.0) continue;
          // Overlap (or a crossing through a vertex): a vertex of one lane within half a lane
          // width of the other's centre line.
          const double close = 0.5 * std::min(a.width_m, b.width_m);
          const bool parallel = std::abs(cross(normalized(a1 - a0), normalized(b1 - b0))) < 0.5;  // within 30 deg
          for (const auto& [p, q0, q1] : {std::tuple{a0, b0, b1}, std::tuple{b0, a0, a1}})
            if (point_segment_distance(p, q0, q1) < close && !(near_end(a, p) && near_end(b, p)))
              fail(a, b, p, parallel ? "lies on top of" : "crosses");
        }
    }
  }

  static constexpr double kMaxVertices = 2'000'000;  // centre-line vertices of all road lanes
  static constexpr double kMaxExtent_m = 20'000.0;   // per side of the network's bounding box

  double vertices_ = 0.0;
  const NetworkSpec& spec_;
  std::vector<Lane> lanes_;
  std::vector<Conflict> conflicts_;
  std::map<std::string, RoadLanes> roads_;
};

}  // namespace

LaneGraph build_lane_graph(const NetworkSpec& spec) { return Builder(spec).build(); }

LaneId resolve_lane(const LaneGraph& graph, const std::string& ref, const SourceRef& where) {
  if (const auto id = graph.find_lane(ref)) {
    if (!graph.lane(*id).is_connector()) return *id;
  }
  const auto slash = ref.rfind('/');
  if (slash == std::string::npos) throw ConfigError(where, "expected a lane reference \"road/lane\", got \"" + ref + "\"");
  const std::string road = ref.substr(0, slash);
  int count = 0;
  for (const Lane& l : graph.lanes())
    if (l.road == road) ++count;
  if (count == 0) throw ConfigError(where, "lane \"" + ref + "\" refers to unknown road \"" + road + "\"");
  throw ConfigError(where, "lane \"" + ref + "\" does not exist: road \"" + road + "\" has lanes 0.." +
                               std::to_string(count - 1));
}

}  // namespace interplay::sim
