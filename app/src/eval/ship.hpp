#pragma once
// What an experiment ships (issue 34): for each trained method, the training seed that the rule on
// models/README.md picks from the training logs alone — the median final training success, the
// lower seed on ties — copied with its logs and a generated card (command, seed, configuration,
// code, machine, wall time over the sittings, sha256, training curves). And the run's results
// without its weights (bench outputs, training logs, job logs): a folder from which
// `interplay experiment CONFIG -o FOLDER --report-only` writes the same tables again.

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "eval/experiment.hpp"

namespace interplay::app {

/// The rule: sort the seeds by final training success, then by seed; the middle one (with an even
/// count, the two middle ones) and every seed whose rate equals one of theirs are the candidates;
/// the lowest-numbered candidate is shipped. `seeds`: (seed number, final success rate). Throws
/// std::invalid_argument on an empty list.
int shipped_seed(std::vector<std::pair<int, double>> seeds);

/// One trained method's choice, from the plan's training folders.
struct ShippingChoice {
  std::string method, label;
  std::vector<std::pair<int, double>> seeds;  ///< seeds with a final rate (finished or not)
  std::vector<int> unfinished;                ///< seeds whose training is not marked done
  int shipped = -1;                           ///< -1 until every seed is done
  std::filesystem::path product, training;    ///< the shipped seed's model or policy, and its training folder
  bool rl = false;
};

/// Every trained method of the plan (a method benched in two worlds counts once); fixed models,
/// CVTR, the oracle and the rule-based ego have nothing to choose.
std::vector<ShippingChoice> shipping_choices(const ExperimentPlan& plan);

/// shipping.md: each method's seeds, their final training success and the seed shipped.
std::string shipping_markdown(const std::vector<ShippingChoice>& choices);
nlohmann::json shipping_json(const std::vector<ShippingChoice>& choices);

/// Where a method's file goes under the models folder: interplay.ipred, ablations/NAME.ipred,
/// rl/NAME.policy.pt.
std::filesystem::path shipped_name(const std::string& method, bool rl);

/// Copies each method's shipped file, its configuration and its logs into `dest` (shipped_name;
/// beside it STEM.config.yaml, STEM.planner_log.csv, STEM.predictor_log.csv or STEM.rl_log.csv)
/// and writes dest/cards.md and dest/cards.json. Throws std::runtime_error, naming them, when a
/// method's trainings are not all done. Returns the files written.
std::vector<std::filesystem::path> ship_models(const ExperimentPlan& plan, const std::string& config_file,
                                               const std::filesystem::path& run, const std::filesystem::path& dest);

/// Copies the run's results without weights, replay buffers or checkpoints into `dest`: every
/// merged bench folder (bench.json, episodes.csv, bench.md, config.yaml), the training folders'
/// config.yaml and logs, the job logs and every job's done marker. Returns the number of files.
std::size_t export_results(const ExperimentPlan& plan, const std::filesystem::path& run, const std::filesystem::path& dest);

/// The lowercase hex SHA-256 of a file's bytes (FIPS 180-4).
std::string sha256_file(const std::filesystem::path& file);
std::string sha256_hex(const std::string& bytes);

}  // namespace interplay::app
