#include "interplay/predictor/json_read.hpp"
#include "interplay/sim/config_error.hpp"
#include "eval/bench.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "interplay/sim/config.hpp"
#include "interplay/sim/scenario.hpp"
#include "core/output.hpp"
#include "eval/stats.hpp"
#include "traffic/traffic_sets.hpp"

namespace interplay::app {

// More seeds than this would take days to run and gigabytes to list: an error, not an allocation.
constexpr std::uint64_t kMaxSeeds = 10'000'000;

std::vector<std::uint64_t> parse_seed_list(const std::string& text) {
  std::vector<std::uint64_t> out;
  std::stringstream ss(text);
  std::string item;
  auto number = [&](const std::string& s) -> std::uint64_t {
    if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos)
      throw std::runtime_error("--seeds: expected numbers and ranges like 0-49 or 1,5,9, got \"" + text + "\"");
    const auto v = parse_exact_uint(s, kMaxSeed);
    if (!v) throw std::runtime_error("--seeds: " + s + " is above the largest seed, " + std::to_string(kMaxSeed));
    return *v;
  };
  while (std::getline(ss, item, ',')) {
    const auto dash = item.find('-');
    if (dash == std::string::npos) {
      out.push_back(number(item));
    } else {
      const std::uint64_t a = number(item.substr(0, dash)), b = number(item.substr(dash + 1));
      if (b < a) throw std::runtime_error("--seeds: bad range \"" + item + "\": expected LO-HI with LO <= HI");
      if (b - a >= kMaxSeeds || out.size() + (b - a + 1) > kMaxSeeds)
        throw std::runtime_error("--seeds: \"" + text + "\" lists more than " + std::to_string(kMaxSeeds) +
                                 " seeds (the limit of one benchmark; shard it with --shard or split it)");
      for (std::uint64_t s = a; s <= b; ++s) out.push_back(s);
    }
    if (out.size() > kMaxSeeds)
      throw std::runtime_error("--seeds: \"" + text + "\" lists more than " + std::to_string(kMaxSeeds) + " seeds (the limit of one benchmark)");
  }
  if (out.empty()) throw std::runtime_error("--seeds: no seeds in \"" + text + "\"");
  std::set<std::uint64_t> unique(out.begin(), out.end());
  if (unique.size() != out.size()) throw std::runtime_error("--seeds: a seed is listed twice in \"" + text + "\"");
  return out;
}

std::pair<int, int> parse_shard(const std::string& text) {
  // Exactly two decimal numbers around one slash: "1/2x", "0/1/5", "-0/2" and " 1/2" are errors.
  const auto slash = text.find('/');
  if (slash != std::string::npos) {
    const auto i = parse_exact_uint(text.substr(0, slash), 100000), n = parse_exact_uint(text.substr(slash + 1), 100000);
    if (i && n && *n >= 1 && *i < *n) return {static_cast<int>(*i), static_cast<int>(*n)};
  }
  throw std::runtime_error("--shard: expected i/n with 0 <= i < n <= 100000, got \"" + text + "\"");
}

namespace {

void sort_episodes(BenchResult& r) {
  std::map<std::string, int> sc, me;
  for (std::size_t k = 0; k < r.scenario_names.size(); ++k) sc[r.scenario_names[k]] = static_cast<int>(k);
  for (std::size_t k = 0; k < r.config.methods.size(); ++k) me[r.config.methods[k]] = static_cast<int>(k);
  std::sort(r.episodes.begin(), r.episodes.end(), [&](const BenchEpisode& a, const BenchEpisode& b) {
    return std::tie(sc[a.scenario], me[a.method], a.seed) < std::tie(sc[b.scenario], me[b.method], b.seed);
  });
}

}  // namespace

BenchResult run_bench(const BenchConfig& cfg, const std::function<void(std::size_t, std::size_t)>& progress) {
  BenchResult r;
  r.config = cfg;
  std::vector<std::shared_ptr<const sim::Scenario>> scenarios;
  for (const std::string& f : cfg.scenario_files) {
    scenarios.push_back(std::make_shared<const sim::Scenario>(with_traffic_sets(sim::load_scenario(f), cfg.traffic_sets)));
    r.scenario_names.push_back(scenarios.back()->name);
  }
  for (const std::string& m : cfg.methods) check_world_method(cfg.world, m);
  // The SUMO world's network, once per scenario (its episodes each start their own sumo).
  std::vector<sim::ExternalTrafficFactory> external;
  for (const auto& sc : scenarios) external.push_back(world_traffic(cfg.world, sc));
  // Jobs in a fixed order; a shard takes every n-th.
  const std::size_t per_group = cfg.seeds.size();
  std::size_t total = 0, finished = 0;
  std::vector<std::vector<std::uint64_t>> group_seeds;
  for (std::size_t s = 0; s < scenarios.size(); ++s)
    for (std::size_t m = 0; m < cfg.methods.size(); ++m) {
      std::vector<std::uint64_t> mine;
      for (std::size_t k = 0; k < per_group; ++k) {
        const std::size_t job = (s * cfg.methods.size() + m) * per_group + k;
        if (static_cast<int>(job % static_cast<std::size_t>(cfg.shard_count)) == cfg.shard_index) mine.push_back(cfg.seeds[k]);
      }
      total += mine.size();
      group_seeds.push_back(mine);
    }
  for (std::size_t s = 0; s < scenarios.size(); ++s)
    for (std::size_t m = 0; m < cfg.methods.size(); ++m) {
      const auto& seeds = group_seeds[s * cfg.methods.size() + m];
      if (seeds.empty()) continue;
      DriverSpec d;
      d.kind = cfg.methods[m] == "rule" ? DriverSpec::Kind::kRuleBased : DriverSpec::Kind::kPlanner;
      d.predictor = cfg.methods[m];
      d.closed_loop = cfg.settings.driving;
      const std::size_t base = finished;
      const int workers = cfg.workers > 0 ? cfg.workers : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
      const auto res = run_episodes(scenarios[s], seeds, workers, cfg.settings.episode, d, nullptr, 0, nullptr, [&](std::size_t n) {
        if (progress) progress(base + n, total);
      }, external[s]);
      finished += seeds.size();
      for (const EpisodeSummary& e : res)
        r.episodes.push_back({r.scenario_names[s], cfg.methods[m], e.seed, sim::to_string(e.outcome), e.time_s, e.steps,
                              e.reason, e.log_hash});
    }
  sort_episodes(r);
  return r;
}

OutcomeStats stats_of(const BenchResult& r, const std::string& method, const std::string& scenario) {
  OutcomeStats st;
  for (const BenchEpisode& e : r.episodes)
    if (e.method == method && (scenario.empty() || e.scenario == scenario)) st.add(e.outcome, e.time_s);
  return st;
}

std::string table_markdown(const BenchResult& r) {
  std::ostringstream o;
  o << "| Method |";
  for (const auto& s : r.scenario_names) o << " " << s << " success | collision | time to goal (s) |";
  o << " Overall success |\n|---|";
  for (std::size_t k = 0; k < r.scenario_names.size(); ++k) o << "---|---|---|";
  o << "---|\n";
  char buf[64];
  for (const std::string& m : r.config.methods) {
    o << "| " << method_label(m) << " |";
    for (const std::string& s : r.scenario_names) {
      const OutcomeStats st = stats_of(r, m, s);
      if (st.episodes == 0) {
        o << " - | - | - |";
        continue;
      }
      std::snprintf(buf, sizeof buf, " %.1f%% | %.1f%% |", 100.0 * st.success_rate(), 100.0 * st.collision_rate());
      o << buf;
      if (st.reached) std::snprintf(buf, sizeof buf, " %.2f |", st.mean_time_to_goal_s());
      else std::snprintf(buf, sizeof buf, " - |");
      o << buf;
    }
    const OutcomeStats all = stats_of(r, m, "");
    if (all.episodes) std::snprintf(buf, sizeof buf, " %.1f%% |\n", 100.0 * all.success_rate());
    else std::snprintf(buf, sizeof buf, " - |\n");
    o << buf;
  }
  return o.str();
}

std::string episodes_csv(const BenchResult& r) {
  std::ostringstream o;
  o << "scenario,method,seed,outcome,time_s,steps,reason,log_hash\n";
  for (const BenchEpisode& e : r.episodes)
    o << e.scenario << "," << e.method << "," << e.seed << "," << e.outcome << "," << e.time_s << "," << e.steps << ",\""
      << e.reason << "\"," << e.log_hash << "\n";
  return o.str();
}

nlohmann::json to_json(const BenchResult& r) {
  nlohmann::json j;
  j["format"] = "interplay-bench-2";
  RunSettings settings = r.config.settings;
  j["config"] = {{"scenario_files", r.config.scenario_files}, {"methods", r.config.methods},
                 {"seeds", r.config.seeds},                  {"shard", {r.config.shard_index, r.config.shard_count}},
                 {"settings", nlohmann::json::parse(sim::to_json_text(sim::describe(settings)))},
                 {"traffic_sets", r.config.traffic_sets}};
  if (r.config.world != "interplay") j["config"]["world"] = r.config.world;
  j["scenarios"] = r.scenario_names;
  nlohmann::json eps = nlohmann::json::array();
  for (const BenchEpisode& e : r.episodes)
    eps.push_back({{"scenario", e.scenario}, {"method", e.method}, {"seed", e.seed}, {"outcome", e.outcome},
                   {"time_s", e.time_s}, {"steps", e.steps}, {"reason", e.reason}, {"log_hash", e.log_hash}});
  j["episodes"] = eps;
  j["table_markdown"] = table_markdown(r);
  return j;
}

namespace {

// A stored result is checked against its own configuration before anything uses it: a hand-edited
// or foreign file must not merge into a table.
void validate_bench_config(const BenchResult& r) {
  const BenchConfig& c = r.config;
  if (c.shard_count < 1 || c.shard_index < 0 || c.shard_index >= c.shard_count)
    throw std::runtime_error("config.shard: expected [i, n] with 0 <= i < n, got [" + std::to_string(c.shard_index) + ", " +
                             std::to_string(c.shard_count) + "]");
  if (r.scenario_names.size() != c.scenario_files.size())
    throw std::runtime_error("scenarios: " + std::to_string(r.scenario_names.size()) + " names for " +
                             std::to_string(c.scenario_files.size()) + " scenario files");
  if (c.methods.empty() || c.seeds.empty()) throw std::runtime_error("config: no methods or no seeds");
  if (std::set<std::uint64_t>(c.seeds.begin(), c.seeds.end()).size() != c.seeds.size())
    throw std::runtime_error("config.seeds: a seed is listed twice");
}

void validate_bench_episode(const BenchResult& r, const BenchEpisode& e, std::size_t k) {
  const std::string at = "episodes[" + std::to_string(k) + "]";
  const auto index_of = [](const auto& list, const auto& value) -> long {
    const auto it = std::find(list.begin(), list.end(), value);
    return it == list.end() ? -1 : static_cast<long>(it - list.begin());
  };
  const long s = index_of(r.scenario_names, e.scenario), m = index_of(r.config.methods, e.method),
             q = index_of(r.config.seeds, e.seed);
  if (s < 0) throw std::runtime_error(at + ".scenario: \"" + e.scenario + "\" is not one of this benchmark's scenarios");
  if (m < 0) throw std::runtime_error(at + ".method: \"" + e.method + "\" is not one of this benchmark's methods");
  if (q < 0) throw std::runtime_error(at + ".seed: " + std::to_string(e.seed) + " is not one of this benchmark's seeds");
  // The job order of run_bench(): this shard holds the jobs j with j % n == i.
  const std::size_t job = (static_cast<std::size_t>(s) * r.config.methods.size() + static_cast<std::size_t>(m)) * r.config.seeds.size() +
                          static_cast<std::size_t>(q);
  if (static_cast<int>(job % static_cast<std::size_t>(r.config.shard_count)) != r.config.shard_index)
    throw std::runtime_error(at + ": " + e.scenario + "/" + e.method + "/" + std::to_string(e.seed) + " does not belong to shard " +
                             std::to_string(r.config.shard_index) + "/" + std::to_string(r.config.shard_count));
  static const std::set<std::string> kOutcomes{"reached_goal", "collision", "off_road", "timeout"};
  if (!kOutcomes.count(e.outcome))
    throw std::runtime_error(at + ".outcome: expected reached_goal, collision, off_road or timeout, got \"" + e.outcome + "\"");
  if (e.steps < 0 || e.steps > 100000000) throw std::runtime_error(at + ".steps: expected a count >= 0, got " + std::to_string(e.steps));
  // time_s is the episode's steps times its scenario's step, which scenario files keep in
  // [0.01, 1] s.
  const double steps = static_cast<double>(e.steps);
  if (!std::isfinite(e.time_s) || e.time_s < 0.01 * steps * (1.0 - 1e-9) || e.time_s > steps * (1.0 + 1e-9))
    throw std::runtime_error(at + ".time_s: expected steps x a step in [0.01, 1] s (" + std::to_string(e.steps) + " steps), got " +
                             std::to_string(e.time_s));
}

}  // namespace

BenchResult bench_from_json(const nlohmann::json& j, const std::string& source) {
  std::string where;  // the field being read, for messages
  try {
    if (!j.is_object()) throw std::runtime_error("expected a JSON object (an interplay bench.json)");
    const std::string format = j.value("format", "");
    if (format != "interplay-bench-1" && format != "interplay-bench-2")
      throw std::runtime_error("not an interplay bench result (expected format interplay-bench-2)");
    BenchResult r;
    where = "config";
    const auto& c = j.at("config");
    where = "config.scenario_files";
    r.config.scenario_files = c.at("scenario_files").get<std::vector<std::string>>();
    where = "config.methods";
    r.config.methods = c.at("methods").get<std::vector<std::string>>();
    where = "config.seeds";
    r.config.seeds = predictor::json_integers<std::uint64_t>(c.at("seeds"));
    where = "config.shard";
    r.config.shard_index = predictor::json_integer<int>(c.at("shard").at(0));
    r.config.shard_count = predictor::json_integer<int>(c.at("shard").at(1));
    where = format == "interplay-bench-1" ? "config.replan_every" : "config.settings";
    if (format == "interplay-bench-1") r.config.settings.driving.replan_every = predictor::json_integer<int>(c.at("replan_every"));  // the rest was the defaults
    else sim::from_json_text(sim::describe(r.config.settings), c.at("settings").dump(), source + " (settings)");
    // Results from before traffic values could be set have none.
    where = "config.traffic_sets";
    if (c.contains("traffic_sets")) r.config.traffic_sets = c.at("traffic_sets").get<std::vector<std::string>>();
    for (const std::string& a : r.config.traffic_sets)
      if (!is_traffic_assignment(a)) throw std::runtime_error("expected traffic.KEY=VALUE assignments, got \"" + a + "\"");
    where = "config.world";
    if (c.contains("world")) r.config.world = c.at("world").get<std::string>();
    if (std::find(world_names().begin(), world_names().end(), r.config.world) == world_names().end())
      throw std::runtime_error("expected interplay or sumo, got \"" + r.config.world + "\"");
    where = "scenarios";
    r.scenario_names = j.at("scenarios").get<std::vector<std::string>>();
    where.clear();
    validate_bench_config(r);
    where = "episodes";
    const auto& eps = j.at("episodes");
    if (!eps.is_array()) throw std::runtime_error("expected a list");
    std::size_t k = 0;
    for (const auto& e : eps) {
      where = "episodes[" + std::to_string(k) + "]";
      BenchEpisode x;
      auto field = [&](const char* key) -> const nlohmann::json& {
        where = "episodes[" + std::to_string(k) + "]." + key;
        return e.at(key);
      };
      x.scenario = field("scenario").get<std::string>();
      x.method = field("method").get<std::string>();
      x.seed = predictor::json_integer<std::uint64_t>(field("seed"));
      x.outcome = field("outcome").get<std::string>();
      x.time_s = field("time_s").get<double>();
      x.steps = predictor::json_integer<long>(field("steps"));
      x.reason = field("reason").get<std::string>();
      x.log_hash = predictor::json_integer<std::uint64_t>(field("log_hash"));
      where.clear();
      r.episodes.push_back(std::move(x));
      validate_bench_episode(r, r.episodes.back(), k++);
    }
    return r;
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(source + ": " + (where.empty() ? "" : where + ": ") + predictor::json_error_text(e));
  } catch (const sim::ConfigError&) {
    throw;  // already names the file and key
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(source + ": " + (where.empty() ? "" : where + ": ") + e.what());
  }
}

BenchResult merge_bench(const std::vector<BenchResult>& parts) {
  if (parts.empty()) throw std::runtime_error("bench-merge: no results given");
  BenchResult r = parts.front();
  r.episodes.clear();
  r.config.shard_index = 0;
  r.config.shard_count = 1;
  std::set<std::tuple<std::string, std::string, std::uint64_t>> seen;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const BenchResult& p = parts[k];
    RunSettings a = p.config.settings, b = r.config.settings;
    if (p.config.methods != r.config.methods || p.config.seeds != r.config.seeds || p.scenario_names != r.scenario_names ||
        p.config.traffic_sets != r.config.traffic_sets || p.config.world != r.config.world || sim::to_json_text(sim::describe(a)) != sim::to_json_text(sim::describe(b)))
      throw std::runtime_error("bench-merge: part " + std::to_string(k + 1) + " is from a different benchmark configuration");
    for (const BenchEpisode& e : p.episodes) {
      if (!seen.insert({e.scenario, e.method, e.seed}).second)
        throw std::runtime_error("bench-merge: episode " + e.scenario + "/" + e.method + "/" + std::to_string(e.seed) +
                                 " appears in two parts");
      r.episodes.push_back(e);
    }
  }
  const std::size_t expected = r.scenario_names.size() * r.config.methods.size() * r.config.seeds.size();
  if (r.episodes.size() != expected)
    throw std::runtime_error("bench-merge: " + std::to_string(r.episodes.size()) + " episodes, expected " +
                             std::to_string(expected) + " (a shard is missing)");
  sort_episodes(r);
  return r;
}

}  // namespace interplay::app
