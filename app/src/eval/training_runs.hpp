#pragma once
// Where each training run of an experiment stands, from its folder and its job log: what a model
// card reports (length, the start and end of the training curves, the final prediction error,
// wall time over the sittings). `interplay experiment --status` prints it while runs go on over
// several sittings; the report writes it as training.md / training.json beside the tables.

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "eval/experiment.hpp"

namespace interplay::app {

/// A CSV file's numeric columns by header name (cells that are not numbers are left out; an
/// absent file gives no columns).
std::map<std::string, std::vector<double>> read_csv_columns(const std::filesystem::path& file);

/// The log file `run_jobs` appends a job's output to.
std::filesystem::path job_log_file(const std::filesystem::path& out, const std::string& job_id);

struct TrainingWindow {
  long long first = 0, last = 0;  ///< episodes, 1-based, inclusive (0, 0: none)
  double success = 0.0, collision = 0.0;
};

struct TrainingRunSummary {
  std::string method, label, seed, job_id;
  std::filesystem::path dir;
  bool rl = false;
  bool started = false;  ///< the folder holds the run's config.yaml
  bool done = false;     ///< the experiment marked the job finished
  bool running = false;  ///< a process holds the folder's lock (its current sitting is not in wall_s)
  long long episodes = 0, planned_episodes = 0;    ///< episodes logged; neural runs: of the configured number
  long long sim_steps = 0, planned_sim_steps = 0;  ///< simulator steps; RL runs: of the budget
  long long gradient_steps = 0;                    ///< neural: predictor steps; RL: updates
  TrainingWindow early, late;                      ///< the first and the last 100 episodes
  bool has_error = false;
  double final_ade = 0.0, final_fde = 0.0;  ///< neural: mean over the logged batches of the last 1000 steps
  int sittings = 0;       ///< sittings whose end the job log records (a killed one leaves no line)
  double wall_s = 0.0;    ///< their wall time, summed
  std::vector<double> sitting_s;     ///< each of those sittings' wall time, in order
  std::vector<std::string> machines; ///< the machines the run's own log names (`machine:` lines), in order of first use
  std::vector<std::string> commits;  ///< the code of the sittings that named it, in order of first use
  int sittings_with_commit = 0;
};

/// Every training run the plan holds (fixed models and CVTR have none), read from `out`.
std::vector<TrainingRunSummary> summarise_training(const ExperimentPlan& plan, const std::filesystem::path& out);

/// The training still to do, at the pace each method's finished runs kept (their wall time per
/// episode, or per simulator step for the RL methods): what `--status` estimates for the sittings ahead.
struct TrainingLeft {
  double seconds = 0.0;                  ///< of one core, summed over the runs with a pace
  int runs = 0;                          ///< unfinished runs counted
  std::vector<std::string> no_pace;      ///< methods with unfinished runs but no finished one yet
};
TrainingLeft training_left(const std::vector<TrainingRunSummary>& runs);

nlohmann::json training_json(const std::vector<TrainingRunSummary>& runs);
std::string training_markdown(const std::vector<TrainingRunSummary>& runs);

}  // namespace interplay::app
