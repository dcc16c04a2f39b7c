#pragma once
// Pictures of a scenario: the road, the ego's start and goal, and (when given) vehicles.

#include <filesystem>
#include <string>
#include <vector>

#include "interplay/sim/scenario.hpp"

namespace interplay::app {

/// A vehicle to draw as an oriented box (world frame).
struct VehicleDraw {
  sim::Pose2 pose;
  double length_m = 5.0;
  double width_m = 2.0;
  bool is_ego = false;
};

/// A path an agent drove.
struct Trail {
  std::vector<sim::Vec2> points;
  bool is_ego = false;
};

struct RenderOptions {
  bool conflict_zones = false;   ///< shade the conflict s-ranges of junction connectors
  bool lane_names = false;       ///< label every lane
  bool flows = true;             ///< mark where traffic flows enter
  double pixels_per_m = 0.0;     ///< 0: fit the longest side to about 1400 px
  std::vector<VehicleDraw> vehicles;
  std::vector<Trail> trails;
  std::vector<sim::Vec2> plan;   ///< the ego's current plan
  std::vector<std::vector<sim::Vec2>> candidates;   ///< the planner's other candidates
  std::vector<std::vector<sim::Vec2>> predictions;  ///< predicted futures of the agents
  std::string subtitle;          ///< e.g. the step and outcome
  std::string title;             ///< empty: the scenario name
};

/// A lane's line at lateral offset `d` (left +) between s0 and s1, through the centre line's
/// vertices; `overlap_m` extends it past both ends (fills of consecutive lanes meet without seams).
std::vector<sim::Vec2> lane_offset_line(const sim::Lane& lane, double d, double s0, double s1, double overlap_m = 0.0);

/// Writes an SVG or PNG (chosen by the extension of `out`). Throws std::runtime_error naming the
/// file when it cannot be written or the extension is neither .svg nor .png.
void render_scenario(const sim::Scenario& scenario, const RenderOptions& options, const std::filesystem::path& out);

}  // namespace interplay::app
