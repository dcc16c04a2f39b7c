#pragma once
// `interplay follow`: one IDM follower behind a recorded leader on a straight lane, the way
// car-following models are calibrated against recorded leaders.

#include <optional>
#include <string>
#include <vector>

#include "interplay/sim/idm.hpp"

namespace interplay::app {

/// A whole string as one finite number (surrounding blanks allowed): "5abc", "nan" and "-inf" are
/// std::runtime_error naming `where` and the text.
double parse_finite(const std::string& text, const std::string& where);

struct LeaderSample {
  double t_s = 0.0;
  double position_m = 0.0;  ///< front bumper along the lane
  double speed_mps = 0.0;
};

struct FollowerRow {
  double t_s = 0.0;
  double position_m = 0.0;  ///< front bumper
  double speed_mps = 0.0;
  double gap_m = 0.0;       ///< leader's rear bumper - follower's front bumper
  double accel_mps2 = 0.0;  ///< applied from t to t + dt
};

/// Reads "t,position,speed" rows (a header line is allowed; `#` comments and blank lines skipped).
/// Times must increase with a constant step. Throws std::runtime_error "FILE:LINE: ..." otherwise.
std::vector<LeaderSample> read_leader_csv(const std::string& file);

/// Parses "v0=..,a=..,b=..,T=..,s0=..,delta=..,bmax=.." onto the defaults; unknown keys, bad
/// numbers and impossible values are errors naming the key.
sim::IdmDriver parse_idm_spec(const std::string& spec);

/// Simulates the follower; start defaults to the leader's speed at the gap s0 + v T behind it.
std::vector<FollowerRow> follow_leader(const std::vector<LeaderSample>& leader, const sim::IdmDriver& idm,
                                       sim::UpdateScheme scheme, double leader_length_m,
                                       std::optional<std::pair<double, double>> follower_start);

}  // namespace interplay::app
