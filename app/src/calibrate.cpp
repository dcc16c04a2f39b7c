#include "calibrate.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "interplay/sim/world.hpp"

namespace interplay::app {

namespace {

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double i = p * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(i));
  const auto hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (i - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

double share_below(const std::vector<double>& v, double x) {
  if (v.empty()) return std::nan("");
  return static_cast<double>(std::count_if(v.begin(), v.end(), [&](double y) { return y < x; })) / static_cast<double>(v.size());
}

}  // namespace

void TrafficStats::add(const std::vector<TrafficSample>& run, double step_s, double sample_every_s) {
  // Per instant (samples are in time order), per road lane, cars sorted by position.
  const long every = std::max(1L, std::lround(sample_every_s / step_s));
  std::map<std::string, double> min_accel, last_speed;
  std::map<std::string, double> standing;
  std::set<std::string> entered_connector;
  std::size_t a = 0;
  while (a < run.size()) {
    std::size_t b = a;
    while (b < run.size() && run[b].t == run[a].t) ++b;
    const long step = std::lround(run[a].t / step_s);
    std::map<std::string, std::vector<const TrafficSample*>> by_lane;
    for (std::size_t i = a; i < b; ++i) {
      const TrafficSample& s = run[i];
      // The realised acceleration (speed change over the step), as SUMO reports it: a standing
      // car's command to brake is not braking.
      if (const auto last = last_speed.find(s.vehicle); last != last_speed.end()) {
        const double acc = (s.speed_mps - last->second) / step_s;
        auto [it, fresh] = min_accel.emplace(s.vehicle, acc);
        if (!fresh) it->second = std::min(it->second, acc);
      }
      last_speed[s.vehicle] = s.speed_mps;
      if (s.connector) {
        entered_connector.insert(s.vehicle);
        if (s.speed_mps < 0.1) standing[s.vehicle] += step_s;
      } else {
        by_lane[s.lane].push_back(&s);
      }
    }
    if (step % every == 0) {
      for (auto& [lane, cars] : by_lane) {
        std::sort(cars.begin(), cars.end(), [](const TrafficSample* x, const TrafficSample* y) { return x->pos_m < y->pos_m; });
        for (std::size_t k = 0; k < cars.size(); ++k) {
          speeds_mps.push_back(cars[k]->speed_mps);
          if (k + 1 < cars.size()) {
            const double gap = cars[k + 1]->pos_m - cars[k + 1]->length_m - cars[k]->pos_m;
            gaps_m.push_back(gap);
            if (cars[k]->speed_mps > 1.0) headways_s.push_back((cars[k + 1]->pos_m - cars[k]->pos_m) / cars[k]->speed_mps);
          }
        }
      }
    }
    a = b;
  }
  for (const auto& [id, m] : min_accel) {
    ++cars;
    cars_braking_4_5 += m <= -4.5;
    cars_braking_8 += m <= -8.0;
  }
  for (const std::string& id : entered_connector) junction_standing_s.push_back(standing.count(id) ? standing[id] : 0.0);
}

nlohmann::json TrafficStats::summary() const {
  nlohmann::json j;
  j["cars"] = cars;
  j["gap_samples"] = gaps_m.size();
  j["gap_median_m"] = percentile(gaps_m, 0.5);
  j["gap_p10_m"] = percentile(gaps_m, 0.1);
  j["gap_share_below_15m"] = share_below(gaps_m, 15.0);
  j["headway_median_s"] = percentile(headways_s, 0.5);
  j["speed_p10_mps"] = percentile(speeds_mps, 0.1);
  j["speed_p50_mps"] = percentile(speeds_mps, 0.5);
  j["speed_p90_mps"] = percentile(speeds_mps, 0.9);
  j["hard_braking_4_5_share"] = cars ? static_cast<double>(cars_braking_4_5) / static_cast<double>(cars) : 0.0;
  j["hard_braking_8_share"] = cars ? static_cast<double>(cars_braking_8) / static_cast<double>(cars) : 0.0;
  j["junction_cars"] = junction_standing_s.size();
  j["junction_standing_mean_s"] = junction_standing_s.empty() ? 0.0 : [&] {
    double s = 0.0;
    for (double x : junction_standing_s) s += x;
    return s / static_cast<double>(junction_standing_s.size());
  }();
  return j;
}

std::vector<TrafficSample> interplay_traffic(const std::shared_ptr<const sim::Scenario>& sc, std::uint64_t seed, double duration_s) {
  sim::World w(sc, seed);
  std::vector<TrafficSample> out;
  const long steps = std::lround(duration_s / sc->simulation.step_s);
  for (long k = 0; k < steps; ++k) {
    w.step();
    const double t = (k + 1) * sc->simulation.step_s;
    for (const sim::AgentState& a : w.agents()) {
      if (a.lane == sim::kNoLane) continue;
      const sim::Lane& l = sc->graph.lane(a.lane);
      out.push_back({t, std::to_string(a.id), l.name, l.is_connector(), a.s_m, a.speed_mps, a.accel_mps2, a.length_m});
    }
  }
  return out;
}

double ks_distance(std::vector<double> a, std::vector<double> b) {
  if (a.empty() || b.empty()) return std::nan("");
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  std::size_t i = 0, j = 0;
  double d = 0.0;
  while (i < a.size() && j < b.size()) {
    const double x = std::min(a[i], b[j]);
    while (i < a.size() && a[i] <= x) ++i;
    while (j < b.size() && b[j] <= x) ++j;
    d = std::max(d, std::abs(static_cast<double>(i) / static_cast<double>(a.size()) - static_cast<double>(j) / static_cast<double>(b.size())));
  }
  return d;
}

nlohmann::json compare(const nlohmann::json& ours, const nlohmann::json& sumo, const TrafficStats& a, const TrafficStats& b) {
  nlohmann::json rows = nlohmann::json::array();
  const auto row = [&](const char* name, double x, double y, double distance, double aim, const char* unit) {
    rows.push_back({{"statistic", name}, {"interplay", x}, {"sumo", y}, {"distance", distance}, {"aim", aim}, {"unit", unit},
                    {"within_aim", std::isfinite(distance) && distance <= aim}});
  };
  const auto d = [&](const char* key) { return ours.at(key).get<double>() - sumo.at(key).get<double>(); };
  row("gap distribution (KS)", std::nan(""), std::nan(""), ks_distance(a.gaps_m, b.gaps_m), 0.10, "");
  row("headway distribution (KS)", std::nan(""), std::nan(""), ks_distance(a.headways_s, b.headways_s), 0.10, "");
  row("median gap", ours["gap_median_m"], sumo["gap_median_m"], std::abs(d("gap_median_m")), 1.5, "m");
  row("median headway", ours["headway_median_s"], sumo["headway_median_s"], std::abs(d("headway_median_s")), 0.15, "s");
  row("speed p10", ours["speed_p10_mps"], sumo["speed_p10_mps"], std::abs(d("speed_p10_mps")), 0.3, "m/s");
  row("speed p50", ours["speed_p50_mps"], sumo["speed_p50_mps"], std::abs(d("speed_p50_mps")), 0.3, "m/s");
  row("speed p90", ours["speed_p90_mps"], sumo["speed_p90_mps"], std::abs(d("speed_p90_mps")), 0.3, "m/s");
  row("hard braking (<= -4.5 m/s^2), share of cars", ours["hard_braking_4_5_share"], sumo["hard_braking_4_5_share"],
      std::abs(d("hard_braking_4_5_share")), 0.01, "");
  return rows;
}

}  // namespace interplay::app
