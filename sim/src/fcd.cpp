#include "interplay/sim/fcd.hpp"

#include <cstdio>

namespace interplay::sim {

namespace {

// RFC 4180 quoting, for ids with commas or quotes (the scenario format does not forbid them).
std::string csv_field(const std::string& v) {
  if (v.find_first_of(",\"\n\r") == std::string::npos) return v;
  std::string q = "\"";
  for (char c : v) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace

std::string fcd_csv_header() {
  return "seed,step,time_s,id,ego,flow,lane,s_m,d_m,x_m,y_m,heading_rad,speed_mps,accel_mps2,length_m,width_m\n";
}

void append_fcd_csv(const EpisodeLog& log, const Scenario& sc, std::string& out) {
  // 9 numbers of at most ~310 characters each ("%.4f" of 1e308) fit: nothing is ever cut.
  char buf[4096];
  for (const EpisodeFrame& f : log.frames)
    for (const AgentState& a : f.agents) {
      std::snprintf(buf, sizeof buf, "%llu,%ld,%.2f,%d,%d,%d,", static_cast<unsigned long long>(log.seed), f.step, f.time_s,
                    static_cast<int>(a.id), a.is_ego ? 1 : 0, static_cast<int>(a.flow));
      out += buf;
      if (a.lane != kNoLane) out += csv_field(sc.graph.lane(a.lane).name);
      // Millimetres and micro-radians: below anything the simulator resolves. "+ 0.0" turns -0 into 0.
      std::snprintf(buf, sizeof buf, ",%.4f,%.4f,%.4f,%.4f,%.6f,%.4f,%.4f,%.3f,%.3f\n", a.s_m + 0.0, a.d_m + 0.0,
                    a.pose.position.x + 0.0, a.pose.position.y + 0.0, a.pose.heading_rad + 0.0, a.speed_mps + 0.0,
                    a.accel_mps2 + 0.0, a.length_m, a.width_m);
      out += buf;
    }
}

}  // namespace interplay::sim
