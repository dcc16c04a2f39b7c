#pragma once
// `interplay bench`: scenarios x methods x seeded traffic flows, headless and in parallel, with the
// paper's result table. Results are per episode, so shards run anywhere merge exactly.

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/episodes.hpp"
#include "core/settings.hpp"
#include "eval/stats.hpp"

namespace interplay::app {

struct BenchConfig {
  std::vector<std::string> scenario_files;
  std::vector<std::string> methods{"cvtr"};  ///< method strings ("cvtr", "neural:FILE"), each drives the planner
  std::vector<std::uint64_t> seeds;          ///< traffic-flow seeds, the same for every scenario
  int workers = 0;                           ///< 0: every core
  int shard_index = 0, shard_count = 1;      ///< this process runs jobs j with j % count == index
  RunSettings settings;                      ///< world, execution, planner (the same for every method)
  /// `--set traffic.driver.KEY=VALUE` / `traffic.vehicle.KEY=VALUE`, applied to every scenario
  /// after its file (traffic_sets.hpp); recorded in bench.json, config.yaml and bench.md.
  std::vector<std::string> traffic_sets;
  /// Whose traffic: "interplay" or "sumo" (world_traffic()); recorded in bench.json only when not
  /// interplay's, so earlier results read as interplay's.
  std::string world = "interplay";
};

struct BenchEpisode {
  std::string scenario;
  std::string method;
  std::uint64_t seed = 0;
  std::string outcome;
  double time_s = 0.0;
  long steps = 0;
  std::string reason;
  std::uint64_t log_hash = 0;
};

struct BenchResult {
  BenchConfig config;
  std::vector<std::string> scenario_names;  ///< in config order
  std::vector<BenchEpisode> episodes;       ///< sorted by scenario, method, seed
};

/// "0-49" or "1,5,9" or "0-9,20-29" to seeds; throws std::runtime_error on anything else.
std::vector<std::uint64_t> parse_seed_list(const std::string& text);
/// "i/n" with 0 <= i < n.
std::pair<int, int> parse_shard(const std::string& text);

BenchResult run_bench(const BenchConfig& config, const std::function<void(std::size_t, std::size_t)>& progress = {});

/// One method's outcomes in one scenario ("" = all scenarios).
OutcomeStats stats_of(const BenchResult& r, const std::string& method, const std::string& scenario);
/// The paper's table: per scenario success, collision and mean time to goal; overall success.
std::string table_markdown(const BenchResult& r);
std::string episodes_csv(const BenchResult& r);
nlohmann::json to_json(const BenchResult& r);
BenchResult bench_from_json(const nlohmann::json& j, const std::string& source);
/// Combines shards of one benchmark; throws std::runtime_error for different configurations,
/// overlapping or missing episodes.
BenchResult merge_bench(const std::vector<BenchResult>& parts);

}  // namespace interplay::app
