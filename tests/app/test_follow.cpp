#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "traffic/follow.hpp"

namespace fs = std::filesystem;
using namespace interplay;

namespace {

// An independent IDM follower, written from Treiber's formulas without the library: the kind of
// reference another simulator provides.
struct Reference {
  double v0, a, b, T, s0, delta, bmax;
  double accel(double v, double gap, double dv) const {
    const double s_star = s0 + std::fmax(0.0, v * T + v * dv / (2.0 * std::sqrt(a * b)));
    const double free = v <= v0 ? a * (1.0 - std::pow(v / v0, delta)) : a * (1.0 - v / v0);
    return gap <= 0 ? -bmax : std::fmax(free - a * (s_star / gap) * (s_star / gap), -bmax);
  }
};

std::vector<app::LeaderSample> scripted_leader() {
  // Cruise, brake hard to a stop, wait, accelerate: 60 s at 0.1 s.
  std::vector<app::LeaderSample> l;
  double x = 60.0, v = 12.0;
  for (int k = 0; k <= 600; ++k) {
    const double t = k * 0.1;
    l.push_back({t, x, v});
    const double a = t < 10 ? 0.0 : t < 14 ? -3.5 : t < 25 ? (v > 0 ? -3.5 : 0.0) : t < 40 ? 1.5 : 0.0;
    const double nv = std::fmax(0.0, v + a * 0.1);
    x += 0.5 * (v + nv) * 0.1;
    v = nv;
  }
  return l;
}

}  // namespace

TEST_CASE("follow: our IDM agrees with an independent implementation to 1e-9 for every scheme") {
  const auto leader = scripted_leader();
  const sim::IdmDriver idm = app::parse_idm_spec("v0=15,a=1.5,b=2.0,T=1.2,s0=2,delta=4");
  const Reference ref{15, 1.5, 2.0, 1.2, 2, 4, 9};
  for (auto scheme : {sim::UpdateScheme::kBallistic, sim::UpdateScheme::kEuler, sim::UpdateScheme::kBallisticClamped}) {
    const auto rows = app::follow_leader(leader, idm, scheme, 5.0, std::make_pair(20.0, 10.0));
    double x = 20.0, v = 10.0, worst = 0.0;
    for (std::size_t k = 0; k < leader.size(); ++k) {
      const double gap = leader[k].position_m - 5.0 - x;
      const double a = ref.accel(v, gap, v - leader[k].speed_mps);
      worst = std::fmax(worst, std::fabs(rows[k].position_m - x));
      worst = std::fmax(worst, std::fabs(rows[k].speed_mps - v));
      worst = std::fmax(worst, std::fabs(rows[k].accel_mps2 - a));
      if (scheme == sim::UpdateScheme::kEuler) {
        v = std::fmax(0.0, v + a * 0.1);
        x += v * 0.1;
      } else if (scheme == sim::UpdateScheme::kBallisticClamped) {
        const double nv = std::fmax(0.0, v + a * 0.1);
        x += 0.5 * (v + nv) * 0.1;
        v = nv;
      } else if (v + a * 0.1 < 0) {
        x -= 0.5 * v * v / a;
        v = 0;
      } else {
        x += v * 0.1 + 0.5 * a * 0.01;
        v += a * 0.1;
      }
    }
    CHECK(worst < 1e-9);
    // It never reverses and never collides on this profile.
    for (const auto& r : rows) {
      CHECK(r.speed_mps >= 0.0);
      CHECK(r.gap_m > 0.0);
    }
  }
}

TEST_CASE("follow: SUMO 1.15's IDM behind a scripted leader, from its stored run (calibration/sumo-idm-follow)") {
  // scripts/sumo-follow wrote these: the leader as SUMO moved it and SUMO's IDM follower, 150 s
  // with two stops. ballistic_clamped is SUMO's ballistic IDM, euler SUMO's default update.
  const fs::path dir = fs::path(INTERPLAY_SOURCE_DIR) / "calibration" / "sumo-idm-follow";
  const sim::IdmDriver idm = app::parse_idm_spec("v0=15,a=1.5,b=2,T=1.2,s0=2,delta=4");
  const auto worst_speed = [&](const std::string& method, sim::UpdateScheme scheme) {
    const auto leader = app::read_leader_csv((dir / ("leader_" + method + ".csv")).string());
    const auto sumo = app::read_leader_csv((dir / ("sumo_" + method + ".csv")).string());  // the same columns
    REQUIRE(sumo.size() == 1501);
    const auto rows = app::follow_leader(leader, idm, scheme, 5.0, std::make_pair(20.0, 10.0));
    double worst = 0.0;
    for (std::size_t k = 0; k < rows.size(); ++k) {
      worst = std::fmax(worst, std::fabs(rows[k].speed_mps - sumo[k].speed_mps));
      worst = std::fmax(worst, std::fabs(rows[k].position_m - sumo[k].position_m));
    }
    return worst;
  };
  CHECK(worst_speed("ballistic", sim::UpdateScheme::kBallisticClamped) < 1e-9);
  CHECK(worst_speed("euler", sim::UpdateScheme::kEuler) < 1e-9);
  // The world's ballistic scheme stops inside the step, as SUMO's Krauss cars do: it covers
  // v^2 / (2 |a|) where SUMO's IDM, which clamps its speed at 0, covers v dt / 2 (docs/traffic.md).
  const double stop_inside = worst_speed("ballistic", sim::UpdateScheme::kBallistic);
  CHECK(stop_inside > 1e-5);
  CHECK(stop_inside < 1e-3);
}

TEST_CASE("follow: bad leader files and IDM specs are clear errors") {
  const fs::path dir = fs::temp_directory_path() / "interplay_test_follow";
  fs::create_directories(dir);
  auto write = [&](const char* name, const char* text) {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  };
  CHECK_THROWS_WITH(app::read_leader_csv(write("a.csv", "t,position,speed\n0,10,5\n0.1,10.5,x\n")),
                    doctest::Contains("a.csv:3: speed: expected a number"));
  CHECK_THROWS_WITH(app::read_leader_csv(write("b.csv", "0,10,5\n0.1,10.5,5\n0.3,11,5\n")),
                    doctest::Contains("b.csv:3: t: expected a constant time step"));
  CHECK_THROWS_WITH(app::read_leader_csv(write("c.csv", "time,x,v\n0,1,1\n")), doctest::Contains("c.csv:1: expected the header"));
  CHECK_THROWS_WITH(app::read_leader_csv((dir / "none.csv").string()), doctest::Contains("cannot open"));
  CHECK_THROWS_WITH(app::parse_idm_spec("v0=10,tau=2"), doctest::Contains("unknown key \"tau\""));
  CHECK_THROWS_WITH(app::parse_idm_spec("a=-1"), doctest::Contains("--idm a: expected a value in"));
  const auto rows = app::read_leader_csv(write("ok.csv", "# leader\nt,position,speed\n0,10,5\n0.1,10.5,5\n"));
  CHECK(rows.size() == 2);
}
