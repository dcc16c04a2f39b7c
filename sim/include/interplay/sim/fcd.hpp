#pragma once
// Every vehicle's state at every step of an episode as CSV, in the spirit of SUMO's fcd-output
// (floating car data), so trajectories can be compared with SUMO's or analysed elsewhere.
//
// Columns (one row per vehicle and step, steps in order, vehicles by id):
//   seed, step, time_s        the episode's seed; world step (0 = first warm-up step); its time
//   id, ego, flow             vehicle id; 1 for the ego; the flow it came from (-1: the ego)
//   lane, s_m, d_m            lane name ("" when on no lane); front bumper along it; offset from its centre (left +)
//   x_m, y_m, heading_rad     centre of the body; heading counter-clockwise from +x (east)
//   speed_mps, accel_mps2     along the heading
//   length_m, width_m         the body

#include <string>

#include "interplay/sim/episode.hpp"
#include "interplay/sim/scenario.hpp"

namespace interplay::sim {

/// The header line (with its newline).
std::string fcd_csv_header();
/// Appends the rows of every frame of `log` (lane names from `scenario`'s graph).
void append_fcd_csv(const EpisodeLog& log, const Scenario& scenario, std::string& out);

}  // namespace interplay::sim
