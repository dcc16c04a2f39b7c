// `interplay follow`: one IDM follower behind a recorded leader (calibration against traces).

#include <cstdio>
#include <map>
#include <optional>

#include "commands.hpp"
#include "traffic/follow.hpp"

namespace interplay::app {

void add_follow(CLI::App& cli, Commands& c) {
  struct Opts {
    std::string leader_csv, idm_spec, start;
    sim::UpdateScheme scheme = sim::UpdateScheme::kBallistic;
    double leader_length = 5.0;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = cli.add_subcommand("follow", "an IDM follower behind a recorded leader (CSV t,position,speed)");
  cmd->add_option("leader", o->leader_csv, "leader CSV: t, front-bumper position, speed")->required();
  cmd->add_option("--idm", o->idm_spec, "v0=..,a=..,b=..,T=..,s0=..,delta=..[,bmax=..] (defaults 13.89,2.6,4.5,1,2.5,4,9)");
  cmd->add_option("--scheme", o->scheme,
                  "update scheme: ballistic (stops inside the step), euler (semi-implicit), ballistic_clamped (SUMO's ballistic IDM)")
      ->transform(CLI::CheckedTransformer(std::map<std::string, sim::UpdateScheme>{{"ballistic", sim::UpdateScheme::kBallistic},
                                                                                   {"euler", sim::UpdateScheme::kEuler},
                                                                                   {"ballistic_clamped", sim::UpdateScheme::kBallisticClamped}}));
  cmd->add_option("--leader-length", o->leader_length, "leader length (m)")->check(CLI::Range(0.0, 50.0));
  cmd->add_option("--follower-start", o->start, "POSITION,SPEED of the follower's front bumper at t0");
  c.add(cmd, [o, &out = c.out] {
    const auto leader = read_leader_csv(o->leader_csv);
    const sim::IdmDriver idm = parse_idm_spec(o->idm_spec);
    std::optional<std::pair<double, double>> fs;
    if (!o->start.empty()) {
      const auto comma = o->start.find(',');
      if (comma == std::string::npos) throw std::runtime_error("--follower-start: expected POSITION,SPEED");
      fs = {parse_finite(o->start.substr(0, comma), "--follower-start: POSITION of \"" + o->start + "\""),
            parse_finite(o->start.substr(comma + 1), "--follower-start: SPEED of \"" + o->start + "\"")};
      if (fs->second < 0) throw std::runtime_error("--follower-start: the speed must be >= 0");
    }
    const auto rows = follow_leader(leader, idm, o->scheme, o->leader_length, fs);
    nlohmann::json j;
    j["scheme"] = sim::update_scheme_name(o->scheme);
    j["idm"] = {{"v0", idm.v0_mps}, {"a", idm.a_max_mps2}, {"b", idm.b_mps2}, {"T", idm.T_s},
                {"s0", idm.s0_m},   {"delta", idm.delta},  {"bmax", idm.emergency_mps2}};
    j["leader_length_m"] = o->leader_length;
    nlohmann::json arr = nlohmann::json::array();
    for (const auto& r : rows)
      arr.push_back({{"t", r.t_s}, {"position", r.position_m}, {"speed", r.speed_mps}, {"gap", r.gap_m}, {"acceleration", r.accel_mps2}});
    j["follower"] = arr;
    out.emit(j, [&] {
      std::printf("t,position,speed,gap,acceleration\n");
      for (const auto& r : rows)
        std::printf("%.10g,%.17g,%.17g,%.17g,%.17g\n", r.t_s, r.position_m, r.speed_mps, r.gap_m, r.accel_mps2);
    });
    return 0;
  });
}

}  // namespace interplay::app
