#pragma once
// `interplay evaluate`: prediction quality where it matters (docs/counterfactual.md). Test
// episodes are driven by a method; at their planning cycles every candidate's true futures come
// from forks of the world (the oracle's rollouts), and each evaluated predictor's futures for the
// same candidates are compared with them: displacement errors for the executed candidate and the
// others, the reaction error (the predicted change of an agent's future between two candidates
// against the true change), the cost features that read predictions, and how often the choice
// would change. Every failed episode is attributed to a cause.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "interplay/sim/episode.hpp"
#include "core/settings.hpp"

namespace interplay::app {

struct EvaluateConfig {
  std::vector<std::string> scenario_files;
  std::vector<std::string> drivers{"cvtr"};   ///< methods that drive the episodes (cvtr, oracle, neural:FILE)
  std::vector<std::string> predictors{"cvtr"};  ///< methods whose futures are evaluated (the oracle is always a row)
  std::vector<std::uint64_t> seeds;
  int every = 1;                  ///< predictors are evaluated at every n-th planning cycle (the attribution sees all)
  int workers = 0;                ///< 0: every core
  RunSettings settings;
  std::vector<std::string> traffic_sets;
  double interacting_m = 0.5;     ///< an agent whose true future differs this much between two candidates interacts with the ego
  double miss_m = 2.0;            ///< a miss: final displacement error above this
  double window_s = 3.0;          ///< attribution: the planning cycles this long before a failure
  std::size_t scatter_points = 20000;  ///< at most this many points per predictor in the reaction figure
};

/// A mean kept as sum and count (merged in episode order, so any worker count gives the same bits).
struct MeanAcc {
  double sum = 0.0;
  long n = 0;
  void add(double v) {
    sum += v;
    ++n;
  }
  void merge(const MeanAcc& o) {
    sum += o.sum;
    n += o.n;
  }
  double value() const { return n > 0 ? sum / static_cast<double>(n) : 0.0; }
};

/// Displacement and reaction errors of one predictor for one class of agents.
struct FutureStats {
  MeanAcc ade_executed, fde_executed, miss_executed;  ///< the candidate the driver executed
  MeanAcc ade_other, fde_other, miss_other;           ///< every other candidate
  MeanAcc reaction_error;  ///< mean over 3 s of |predicted change - true change| between a candidate and the executed one
  MeanAcc true_change, predicted_change;  ///< mean over 3 s of |true change|, |predicted change|
  void merge(const FutureStats& o);
};

/// What one predictor's futures do to the cost and the choice.
struct CostStats {
  MeanAcc collision_error, ttc_error, d2a_error;  ///< |feature with the predictions - feature with the true futures|
  long candidates = 0, truly_colliding = 0;       ///< candidates whose true future has the ego in contact within 3 s
  long false_safe = 0;   ///< collision feature 0 while the true future collides
  long false_alarm = 0;  ///< collision feature > 0 while the true future does not collide
  long cycles = 0, choice_changed = 0;  ///< the choice under these predictions differs from the choice under the true futures
  long choice_collides = 0;             ///< the choice under these predictions has a truly colliding future
  void merge(const CostStats& o);
};

struct PredictorEval {
  std::string method, label;
  FutureStats interacting, independent;  ///< agents whose true future depends on the ego's plan, and the others
  CostStats cost;
  std::vector<std::pair<float, float>> scatter;  ///< (true change, predicted change) pairs, for the figure
};

/// Why a failed episode failed (the cycles within window_s before its end).
struct FailureCause {
  std::uint64_t seed = 0;
  std::string outcome;  ///< collision, off_road, timeout
  /// collision / off road: no_safe_candidate (no candidate's true future was free of contact at any
  /// cycle of the window: the candidate set or the world), beyond_cycle (at the last cycle that had a
  /// safe candidate the chosen one was safe: the trap lay beyond it), cost (the true futures under the
  /// same cost choose a colliding candidate too), prediction_miss (the predictor called the chosen
  /// candidate collision-free, its true future collides), prediction_alarm (the chosen candidate was
  /// predicted colliding, as every candidate was: emergency braking into a contact a safe candidate
  /// avoided); timeout: timeout.
  std::string cause;
  /// For cost: unobserved (the car it hits is not among the five neighbours any predictor sees),
  /// blind (the collision feature sees no contact in the true futures) or flagged (every
  /// candidate was flagged, the emergency braking collides too).
  std::string detail;
  double tracking_m = 0.0;      ///< cost: how far the executed ego strayed from the chosen plan's points before the contact
  double at_s = 0.0;            ///< time since the ego appeared of the deciding cycle (-1: none)
  std::string oracle_outcome;   ///< the oracle driving the same seed ("": the driver is the oracle)
};

/// What the attribution needs of one planning cycle of the driver.
struct CycleRecord {
  double time_s = 0.0;                 ///< since the ego appeared
  bool chosen_collides = false;        ///< the executed candidate's true future has the ego in contact within 3 s
  bool chosen_predicted_safe = false;  ///< the driver's own cost saw no collision for it
  bool any_safe = false;               ///< some candidate's true future is free of contact
  bool truth_choice_collides = false;  ///< the choice under the true futures (same cost) collides
  bool truth_choice_unobserved = false;  ///< ... with a car that is not among the observation's five neighbours
  bool truth_choice_flagged = false;     ///< ... and the cost's collision feature flagged it (chosen as every candidate was)
  double truth_choice_tracking_m = 0.0;  ///< the most the executed ego strays from that candidate's planned points before the contact
};

/// The cause of a failed episode (outcome and end time since the ego appeared) from its cycles:
/// the last cycle within `window_s` of the end that had a contact-free candidate decides (the
/// causes as FailureCause::cause lists them).
FailureCause attribute_failure(const std::vector<CycleRecord>& records, sim::EpisodeEvent outcome, double end_s, double window_s);

struct ScenarioEval {
  std::string scenario;
  long episodes = 0, cycles = 0, evaluated_cycles = 0;
  long reached_goal = 0;
  std::vector<PredictorEval> predictors;  ///< the oracle's row first
  std::vector<FailureCause> failures;
};

struct DriverEval {
  std::string method, label;
  std::vector<ScenarioEval> scenarios;
};

struct EvaluateResult {
  EvaluateConfig config;
  std::vector<DriverEval> drivers;
};

EvaluateResult run_evaluate(const EvaluateConfig& config, const std::function<void(const std::string&)>& progress = {});

std::string evaluate_markdown(const EvaluateResult& result);
nlohmann::json to_json(const EvaluateResult& result);
/// The reaction figure (.svg / .png): per predictor, true against predicted change of an agent's
/// future between two candidates; the diagonal is a perfect reaction, CVTR's row lies on y = 0.
void write_reaction_figure(const EvaluateResult& result, const std::filesystem::path& file);

}  // namespace interplay::app
