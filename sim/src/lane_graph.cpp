#include "interplay/sim/lane_graph.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <unordered_map>

#include "spatial_index.hpp"

namespace interplay::sim {

const char* to_string(Turn t) {
  switch (t) {
    case Turn::kStraight: return "straight";
    case Turn::kLeft: return "left";
    case Turn::kRight: return "right";
    case Turn::kNone: break;
  }
  return "none";
}

const char* to_string(Conflict::Kind k) {
  switch (k) {
    case Conflict::Kind::kCrossing: return "crossing";
    case Conflict::Kind::kMerging: return "merging";
    case Conflict::Kind::kAdjacentMerge: return "adjacent-merge";
  }
  return "?";
}

LaneGraph::LaneGraph() { index(); }

LaneGraph::LaneGraph(std::vector<Lane> lanes, std::vector<Conflict> conflicts)
    : lanes_(std::move(lanes)), conflicts_(std::move(conflicts)) {
  index();
}

LaneGraph::LaneGraph(const LaneGraph& other)
    : lanes_(other.lanes_),
      conflicts_(other.conflicts_),
      conflicts_by_lane_(other.conflicts_by_lane_),
      spatial_(std::make_unique<SpatialIndex>(*other.spatial_)) {}

LaneGraph& LaneGraph::operator=(const LaneGraph& other) {
  if (this != &other) *this = LaneGraph(other);
  return *this;
}

LaneGraph::LaneGraph(LaneGraph&&) noexcept = default;
LaneGraph& LaneGraph::operator=(LaneGraph&&) noexcept = default;
LaneGraph::~LaneGraph() = default;

void LaneGraph::index() {
  spatial_ = std::make_unique<SpatialIndex>(lanes_);
  conflicts_by_lane_.assign(lanes_.size(), {});
  for (std::size_t k = 0; k < conflicts_.size(); ++k) {
    conflicts_by_lane_.at(static_cast<std::size_t>(conflicts_[k].lane_a)).push_back(static_cast<int>(k));
    conflicts_by_lane_.at(static_cast<std::size_t>(conflicts_[k].lane_b)).push_back(static_cast<int>(k));
  }
}

std::optional<LaneId> LaneGraph::find_lane(const std::string& name) const {
  for (const Lane& l : lanes_)
    if (l.name == name) return l.id;
  return std::nullopt;
}

Aabb LaneGraph::bounds() const {
  Aabb b;
  for (const Lane& l : lanes_) b.expand(l.centre.bounds().inflated(0.5 * l.width_m));
  return b;
}

namespace {

struct Candidate {
  LanePoint point;
  bool in_range = false;   // s within [0, length]
  double heading_rad = 0;  // lane heading at s
};

// The better of two candidates for one query: in-range before extrapolated, heading-compatible
// before opposed, then smaller |d| relative to the lane's half width.
bool better(const Candidate& a, const Candidate& b, const std::optional<double>& heading, double a_half,
            double b_half) {
  if (a.in_range != b.in_range) return a.in_range;
  if (heading) {
    const bool a_ok = std::abs(wrap_angle(a.heading_rad - *heading)) < 0.5 * std::numbers::pi;
    const bool b_ok = std::abs(wrap_angle(b.heading_rad - *heading)) < 0.5 * std::numbers::pi;
    if (a_ok != b_ok) return a_ok;
  }
  return std::abs(a.point.d_m) / a_half < std::abs(b.point.d_m) / b_half;
}

}  // namespace

std::vector<LanePoint> LaneGraph::project_all(Vec2 p, double margin_m) const {
  margin_m = std::min(margin_m, SpatialIndex::kMaxMarginM);
  // Per lane keep the smallest-|d| in-range foot point.
  std::vector<LanePoint> out;
  spatial_->for_each_near(p, [&](const SegmentRef& r) {
    const Lane& lane = lanes_[static_cast<std::size_t>(r.lane)];
    const auto f = lane.centre.project_on_segment(r.segment, p, false);
    if (!f || std::abs(f->d_m) > 0.5 * lane.width_m + margin_m) return;
    const LanePoint lp{r.lane, std::clamp(f->s_m, 0.0, lane.length_m()), f->d_m, true};
    for (LanePoint& o : out)
      if (o.lane == r.lane) {
        if (std::abs(lp.d_m) < std::abs(o.d_m)) o = lp;
        return;
      }
    out.push_back(lp);
  });
  std::sort(out.begin(), out.end(), [](const LanePoint& a, const LanePoint& b) { return a.lane < b.lane; });
  return out;
}

std::optional<LanePoint> LaneGraph::project(Vec2 p, std::optional<double> heading_rad, double margin_m,
                                            double search_radius_m) const {
  margin_m = std::min(margin_m, SpatialIndex::kMaxMarginM);
  std::optional<Candidate> best;
  double best_half = 1.0;
  auto consider = [&](const SegmentRef& r, bool require_inside) {
    const Lane& lane = lanes_[static_cast<std::size_t>(r.lane)];
    // The end segments of lanes without successor/predecessor extend past the lane end so that a
    // car slightly beyond a dead end still has a lane.
    const bool first = r.segment == 0, last = r.segment + 1 == lane.centre.segment_count();
    const bool may_extend = (first && lane.predecessors.empty()) || (last && lane.successors.empty());
    const auto f = lane.centre.project_on_segment(r.segment, p, may_extend);
    if (!f) return;
    const double half = 0.5 * lane.width_m;
    const bool inside = std::abs(f->d_m) <= half + margin_m;
    if (require_inside && !inside) return;
    Candidate c;
    c.in_range = f->s_m >= 0.0 && f->s_m <= lane.length_m();
    if (!c.in_range && std::max(-f->s_m, f->s_m - lane.length_m()) > half) return;  // too far past the end
    c.point = LanePoint{r.lane, f->s_m, f->d_m, inside};
    if (heading_rad) c.heading_rad = lane.centre.heading(f->s_m);  // a binary search: only when needed
    if (!best || better(c, *best, heading_rad, half, best_half)) {
      best = c;
      best_half = half;
    }
  };
  spatial_->for_each_near(p, [&](const SegmentRef& r) { consider(r, true); });
  if (best) return best->point;
  for (const SegmentRef* r : spatial_->within(p, search_radius_m)) consider(*r, false);
  if (best && std::abs(best->point.d_m) <= search_radius_m) return best->point;
  return std::nullopt;
}

LanePoint LaneGraph::project_on_lane(LaneId id, Vec2 p) const {
  const Lane& l = lane(id);
  const FrenetCoord f = l.centre.project(p);
  return {id, f.s_m, f.d_m, std::abs(f.d_m) <= 0.5 * l.width_m && f.s_m >= 0.0 && f.s_m <= l.length_m()};
}

LanePoint LaneGraph::project_on_lane(LaneId id, Vec2 p, double s_hint_m, double window_m) const {
  const Lane& l = lane(id);
  const FrenetCoord f = l.centre.project_near(p, s_hint_m, window_m);
  return {id, f.s_m, f.d_m, std::abs(f.d_m) <= 0.5 * l.width_m && f.s_m >= 0.0 && f.s_m <= l.length_m()};
}

Pose2 LaneGraph::pose_at(LaneId id, double s_m, double d_m) const {
  const Lane& l = lane(id);
  return {l.centre.position(s_m, d_m, true), l.centre.heading(s_m)};
}

bool LaneGraph::on_road(Vec2 p, double margin_m) const {
  bool found = false;
  spatial_->for_each_near(p, [&](const SegmentRef& r) {
    if (found) return;
    const Lane& lane = lanes_[static_cast<std::size_t>(r.lane)];
    const auto f = lane.centre.project_on_segment(r.segment, p, false);
    found = f && std::abs(f->d_m) <= 0.5 * lane.width_m + margin_m;
  });
  return found;
}

std::vector<LaneId> LaneGraph::shortest_route(LaneId from, LaneId to, double lane_change_cost_m) const {
  // Dijkstra over lanes; reaching a lane by its successor link costs that lane's length, by a lane
  // change a fixed penalty (the car keeps its s, so the target's length is not re-driven).
  const std::size_t n = lanes_.size();
  if (from < 0 || to < 0 || static_cast<std::size_t>(from) >= n || static_cast<std::size_t>(to) >= n) return {};
  std::vector<double> cost(n, std::numeric_limits<double>::infinity());
  std::vector<LaneId> prev(n, kNoLane);
  using Item = std::pair<double, LaneId>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  cost[static_cast<std::size_t>(from)] = 0.0;
  open.push({0.0, from});
  while (!open.empty()) {
    // Plain variables, not a structured binding: the lambda below captures them (clang 14,
    // which builds the fuzzers, cannot capture bindings).
    const double c = open.top().first;
    const LaneId id = open.top().second;
    open.pop();
    if (c > cost[static_cast<std::size_t>(id)]) continue;
    if (id == to) break;
    const Lane& l = lane(id);
    auto relax = [&](LaneId next, double step) {
      if (next == kNoLane) return;
      const double nc = c + step;
      if (nc < cost[static_cast<std::size_t>(next)]) {
        cost[static_cast<std::size_t>(next)] = nc;
        prev[static_cast<std::size_t>(next)] = id;
        open.push({nc, next});
      }
    };
    for (LaneId s : l.successors) relax(s, lane(s).length_m());
    if (l.change_left_allowed) relax(l.left, lane_change_cost_m);
    if (l.change_right_allowed) relax(l.right, lane_change_cost_m);
  }
  if (!std::isfinite(cost[static_cast<std::size_t>(to)])) return {};
  std::vector<LaneId> route;
  for (LaneId id = to; id != kNoLane; id = prev[static_cast<std::size_t>(id)]) route.push_back(id);
  std::reverse(route.begin(), route.end());
  return route;
}

int LaneGraph::lane_changes(const std::vector<LaneId>& route) const {
  int changes = 0;
  for (std::size_t k = 0; k + 1 < route.size(); ++k) {
    const auto& succ = lane(route[k]).successors;
    changes += std::find(succ.begin(), succ.end(), route[k + 1]) == succ.end();
  }
  return changes;
}

double LaneGraph::route_distance_m(const std::vector<LaneId>& route, const LanePoint& from,
                                   const LanePoint& to) const {
  if (route.empty()) return 0.0;
  double total = 0.0;
  double s = from.s_m;
  for (std::size_t i = 0; i + 1 < route.size(); ++i) {
    const Lane& cur = lane(route[i]);
    if (std::find(cur.successors.begin(), cur.successors.end(), route[i + 1]) != cur.successors.end()) {
      total += cur.length_m() - s;
      s = 0.0;
    } else {
      s = project_on_lane(route[i + 1], cur.centre.position(s)).s_m;
    }
  }
  return total + (to.s_m - s);
}

std::vector<Vec2> LaneGraph::route_centre_line(const std::vector<LaneId>& route, double start_s_m, double end_s_m,
                                               double change_length_m) const {
  std::vector<Vec2> pts;
  if (route.empty()) return pts;
  auto append = [&](const Lane& l, double s0, double s1) {
    if (s1 < s0) return;
    pts.push_back(l.centre.position(s0));
    for (std::size_t i = 1; i + 1 < l.centre.points().size(); ++i)
      if (l.centre.s_at_vertex(i) > s0 && l.centre.s_at_vertex(i) < s1) pts.push_back(l.centre.points()[i]);
    pts.push_back(l.centre.position(s1));
  };
  double s = start_s_m;
  for (std::size_t i = 0; i + 1 < route.size(); ++i) {
    const Lane& cur = lane(route[i]);
    const Lane& next = lane(route[i + 1]);
    if (std::find(cur.successors.begin(), cur.successors.end(), next.id) != cur.successors.end()) {
      append(cur, s, cur.length_m());
      s = 0.0;
      continue;
    }
    // Lane change: blend from one centre line to the other with a smoothstep of the progress.
    const double s_end = std::min(cur.length_m(), s + change_length_m);
    const int n = std::max(2, static_cast<int>(std::ceil((s_end - s) / 1.0)));
    for (int k = 0; k <= n; ++k) {
      const double sk = s + (s_end - s) * k / n;
      const double u = static_cast<double>(k) / n, w = u * u * (3.0 - 2.0 * u);
      const Vec2 a = cur.centre.position(sk);
      const Vec2 b = next.centre.position(project_on_lane(next.id, a).s_m);
      pts.push_back(a * (1.0 - w) + b * w);
    }
    s = project_on_lane(next.id, pts.back()).s_m;
  }
  append(lane(route.back()), s, end_s_m);
  // Drop repeated points where pieces meet.
  pts.erase(std::unique(pts.begin(), pts.end(), [](Vec2 a, Vec2 b) { return distance(a, b) < 1e-6; }), pts.end());
  return pts;
}

LaneId LaneGraph::next_lane(LaneId id, const std::vector<LaneId>* route) const {
  const Lane& l = lane(id);
  if (l.successors.empty()) return kNoLane;
  if (route) {
    // A successor that the route uses, or one from which a route lane is a lane change away.
    for (LaneId s : l.successors)
      if (std::find(route->begin(), route->end(), s) != route->end()) return s;
  }
  // Straightest continuation: the smallest heading change over the successor's length.
  LaneId best = l.successors.front();
  double best_turn = 1e9;
  for (LaneId s : l.successors) {
    const Lane& sl = lane(s);
    const double turn = std::abs(wrap_angle(sl.centre.heading(sl.length_m()) - sl.centre.heading(0.0)));
    if (turn < best_turn) {
      best_turn = turn;
      best = s;
    }
  }
  return best;
}

LocalMap LaneGraph::local_map(const Pose2& pose, const std::vector<LaneId>* route) const {
  LocalMap map;
  const auto here = project(pose.position, pose.heading_rad, 0.5, 5.0);
  if (!here) return map;
  const Lane& own = lane(here->lane);
  // The lanes side by side with the agent's, right to left; a window of three that holds the
  // agent's lane, as far right as possible (so slot 0 is always a real lane, which the predictor
  // never masks).
  std::vector<LaneId> row;
  LaneId rightmost = own.id;
  for (int guard = 0; lane(rightmost).right != kNoLane && guard < 64; ++guard) rightmost = lane(rightmost).right;
  for (LaneId id = rightmost; id != kNoLane && row.size() < 64; id = lane(id).left) row.push_back(id);
  const auto own_index = static_cast<long>(std::find(row.begin(), row.end(), own.id) - row.begin());
  const long first = std::clamp(own_index - 1, 0L, std::max(0L, static_cast<long>(row.size()) - LocalMap::kPaths));
  std::array<LaneId, LocalMap::kPaths> slots{kNoLane, kNoLane, kNoLane};
  for (long k = 0; k < LocalMap::kPaths && first + k < static_cast<long>(row.size()); ++k)
    slots[static_cast<std::size_t>(k)] = row[static_cast<std::size_t>(first + k)];

  for (int k = 0; k < LocalMap::kPaths; ++k) {
    LaneId id = slots[static_cast<std::size_t>(k)];
    map.start_lane[static_cast<std::size_t>(k)] = id;
    if (id == kNoLane) continue;
    double s = (id == own.id) ? here->s_m : project_on_lane(id, pose.position).s_m;
    s = std::max(0.0, s);
    int n = 0;
    while (n < LocalMap::kWaypoints && id != kNoLane) {
      const Lane& l = lane(id);
      if (s > l.length_m()) {
        s -= l.length_m();
        id = next_lane(id, route);
        continue;
      }
      MapWaypoint& w = map.paths[static_cast<std::size_t>(k)][static_cast<std::size_t>(n++)];
      w.position = l.centre.position(s);
      w.heading_rad = l.centre.heading(s);
      w.speed_limit_mps = l.speed_limit_mps;
      s += LocalMap::kSpacingM;
    }
    map.valid[static_cast<std::size_t>(k)] = n;
  }
  return map;
}

}  // namespace interplay::sim
