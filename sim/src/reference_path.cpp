#include "interplay/sim/reference_path.hpp"

#include <algorithm>
#include <stdexcept>

namespace interplay::sim {

LaneId ReferencePath::lane_at(double s_m) const {
  const auto it = std::upper_bound(lane_start_m.begin(), lane_start_m.end(), s_m);
  if (it == lane_start_m.begin()) return lanes.front();
  return lanes[static_cast<std::size_t>(it - lane_start_m.begin() - 1)];
}

double ReferencePath::speed_limit_at(const LaneGraph& graph, double s_m) const {
  return graph.lane(lane_at(s_m)).speed_limit_mps;
}

ReferencePath build_reference_path(const LaneGraph& graph, LaneId start_lane, double start_s_m, double back_m,
                                   double ahead_m, const std::vector<LaneId>* route) {
  ReferencePath path;
  std::vector<Vec2> pts;
  const Lane& first = graph.lane(start_lane);
  const double s0 = std::clamp(start_s_m - back_m, 0.0, first.length_m());
  double covered = -std::min(back_m, std::max(start_s_m, 0.0));  // relative to the origin point
  LaneId id = start_lane;
  double from = s0;
  double line_s = 0.0;
  while (id != kNoLane) {
    const Lane& l = graph.lane(id);
    path.lanes.push_back(id);
    path.lane_start_m.push_back(line_s - from);
    auto add = [&](Vec2 p) {
      if (pts.empty() || distance(pts.back(), p) > 1e-6) {
        if (!pts.empty()) line_s += distance(pts.back(), p);
        pts.push_back(p);
      }
    };
    add(l.centre.position(from));
    for (std::size_t i = 1; i + 1 < l.centre.points().size(); ++i)
      if (l.centre.s_at_vertex(i) > from) add(l.centre.points()[i]);
    add(l.centre.position(l.length_m()));
    covered += l.length_m() - from;
    if (covered >= ahead_m) break;
    id = graph.next_lane(id, route);
    from = 0.0;
  }
  if (pts.size() < 2) throw std::invalid_argument("reference path: too short to form a line");
  path.line = Polyline(std::move(pts), first.centre.heading(s0));
  path.origin_s_m = std::max(start_s_m, 0.0) - s0;
  return path;
}

}  // namespace interplay::sim
