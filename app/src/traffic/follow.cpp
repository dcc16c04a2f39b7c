#include "interplay/sim/files.hpp"
#include "traffic/follow.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

namespace interplay::app {

namespace {

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string item;
  while (std::getline(ss, item, sep)) {
    const auto b = item.find_first_not_of(" \t\r");
    const auto e = item.find_last_not_of(" \t\r");
    out.push_back(b == std::string::npos ? "" : item.substr(b, e - b + 1));
  }
  return out;
}

}  // namespace

double parse_finite(const std::string& text, const std::string& where) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  while (used < text.size() && std::isspace(static_cast<unsigned char>(text[used]))) ++used;
  if (used == 0 || used != text.size() || !std::isfinite(v))
    throw std::runtime_error(where + ": expected a number, got \"" + text + "\"");
  return v;
}


std::vector<LeaderSample> read_leader_csv(const std::string& file) {
  std::istringstream in(sim::read_file(file));
  std::vector<LeaderSample> rows;
  std::string line;
  int n = 0;
  bool header_seen = false;
  while (std::getline(in, line)) {
    ++n;
    const std::string where = file + ":" + std::to_string(n);
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[line.find_first_not_of(" \t")] == '#') continue;
    const auto cols = split(line, ',');
    if (!header_seen && rows.empty() && !cols.empty() && !cols[0].empty() &&
        (std::isalpha(static_cast<unsigned char>(cols[0][0])) != 0)) {
      header_seen = true;
      if (cols.size() < 3 || cols[0] != "t" || cols[1] != "position" || cols[2] != "speed")
        throw std::runtime_error(where + ": expected the header \"t,position,speed\"");
      continue;
    }
    if (cols.size() != 3) throw std::runtime_error(where + ": expected 3 columns t,position,speed, got " + std::to_string(cols.size()));
    LeaderSample s{parse_finite(cols[0], where + ": t"), parse_finite(cols[1], where + ": position"),
                   parse_finite(cols[2], where + ": speed")};
    if (s.speed_mps < 0) throw std::runtime_error(where + ": speed: expected >= 0");
    if (rows.size() >= 10'000'000) throw std::runtime_error(where + ": more than 10000000 samples (the limit)");
    if (!rows.empty()) {
      const double dt = s.t_s - rows.back().t_s;
      if (!(dt > 0)) throw std::runtime_error(where + ": t: expected increasing times");
      if (dt > 10.0) throw std::runtime_error(where + ": t: a step of " + std::to_string(dt) + " s: expected at most 10 s between samples");
      // Positions must agree with the speeds (trapezoidal rule), within what recorded data's noise
      // explains: a leader that jumps or runs backwards is a broken file, not a trajectory.
      const double moved = s.position_m - rows.back().position_m;
      const double mean_v = 0.5 * (s.speed_mps + rows.back().speed_mps);
      if (std::abs(moved / dt - mean_v) > 2.0 + 0.2 * std::max(s.speed_mps, rows.back().speed_mps)) {
        std::ostringstream m;
        m << where << ": position: moves " << moved << " m in " << dt << " s while the speeds say " << mean_v
          << " m/s: expected positions consistent with the speeds";
        throw std::runtime_error(m.str());
      }
      if (rows.size() >= 2) {
        const double dt0 = rows[1].t_s - rows[0].t_s;
        if (std::abs(dt - dt0) > 1e-6 * std::max(1.0, dt0))
          throw std::runtime_error(where + ": t: expected a constant time step (" + std::to_string(dt0) + " s)");
      }
    }
    rows.push_back(s);
  }
  if (rows.size() < 2) throw std::runtime_error(file + ": expected at least two leader samples");
  return rows;
}

sim::IdmDriver parse_idm_spec(const std::string& spec) {
  sim::IdmDriver d;
  struct Key {
    double* field;
    double lo, hi;
  };
  const std::map<std::string, Key> keys{{"v0", {&d.v0_mps, 0.1, 100}},     {"a", {&d.a_max_mps2, 0.01, 20}},
                                        {"b", {&d.b_mps2, 0.01, 20}},      {"T", {&d.T_s, 0.0, 10}},
                                        {"s0", {&d.s0_m, 0.0, 50}},        {"delta", {&d.delta, 0.1, 20}},
                                        {"bmax", {&d.emergency_mps2, 0.1, 1e9}}};
  if (spec.empty()) return d;
  for (const std::string& item : split(spec, ',')) {
    const auto eq = item.find('=');
    if (eq == std::string::npos) throw std::runtime_error("--idm: expected key=value, got \"" + item + "\"");
    const std::string k = item.substr(0, eq);
    const auto it = keys.find(k);
    if (it == keys.end())
      throw std::runtime_error("--idm: unknown key \"" + k + "\": expected v0, a, b, T, s0, delta or bmax");
    const double v = parse_finite(item.substr(eq + 1), "--idm " + k);
    if (v < it->second.lo || v > it->second.hi) {
      std::ostringstream m;
      m << "--idm " << k << ": expected a value in [" << it->second.lo << ", " << it->second.hi << "], got " << v;
      throw std::runtime_error(m.str());
    }
    *it->second.field = v;
  }
  return d;
}

std::vector<FollowerRow> follow_leader(const std::vector<LeaderSample>& leader, const sim::IdmDriver& idm,
                                       sim::UpdateScheme scheme, double leader_length_m,
                                       std::optional<std::pair<double, double>> follower_start) {
  const double dt = leader[1].t_s - leader[0].t_s;
  sim::LongitudinalState f;
  if (follower_start) {
    f = {follower_start->first, follower_start->second};
  } else {
    const double v = leader[0].speed_mps;
    f = {leader[0].position_m - leader_length_m - (idm.s0_m + v * idm.T_s), v};
  }
  const double gap0 = leader[0].position_m - leader_length_m - f.position_m;
  if (gap0 < 0.0) {
    std::ostringstream m;
    m << "--follower-start: the follower's front bumper is " << -gap0 << " m inside its leader at t0 (leader rear at "
      << leader[0].position_m - leader_length_m << " m): expected a position behind it";
    throw std::runtime_error(m.str());
  }
  std::vector<FollowerRow> rows;
  rows.reserve(leader.size());
  for (std::size_t k = 0; k < leader.size(); ++k) {
    const double gap = leader[k].position_m - leader_length_m - f.position_m;
    const double a = sim::idm_acceleration(idm, f.speed_mps, gap, f.speed_mps - leader[k].speed_mps);
    rows.push_back({leader[k].t_s, f.position_m, f.speed_mps, gap, a});
    f = sim::integrate(scheme, f, a, dt);
  }
  return rows;
}

}  // namespace interplay::app
