#include "eval/training_runs.hpp"

#include <algorithm>
#include <cstdio>
#include <regex>
#include <set>
#include <sstream>

#include "interplay/learn/online.hpp"
#include "interplay/learn/rl_train.hpp"
#include "interplay/sim/config.hpp"
#include "interplay/sim/files.hpp"
#include "core/folder_lock.hpp"

namespace interplay::app {

namespace fs = std::filesystem;

std::map<std::string, std::vector<double>> read_csv_columns(const fs::path& file) {
  std::map<std::string, std::vector<double>> cols;
  if (!fs::is_regular_file(file)) return cols;
  std::istringstream in(sim::read_file(file));
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  std::stringstream hs(line);
  for (std::string h; std::getline(hs, h, ',');) names.push_back(h);
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::string v;
    for (std::size_t k = 0; std::getline(ls, v, ',') && k < names.size(); ++k) {
      char* end = nullptr;
      const double x = std::strtod(v.c_str(), &end);
      if (end != v.c_str()) cols[names[k]].push_back(x);
    }
  }
  return cols;
}

fs::path job_log_file(const fs::path& out, const std::string& job_id) {
  std::string name = job_id;
  std::replace(name.begin(), name.end(), '/', '_');
  return out / "logs" / (name + ".log");
}

namespace {

TrainingWindow window(const std::vector<double>& success, const std::vector<double>& collision, std::size_t from, std::size_t to) {
  TrainingWindow w;
  const std::size_t n = std::min({to, success.size(), collision.size()});
  if (from >= n) return w;
  for (std::size_t i = from; i < n; ++i) {
    w.success += success[i];
    w.collision += collision[i];
  }
  w.success /= static_cast<double>(n - from);
  w.collision /= static_cast<double>(n - from);
  w.first = static_cast<long long>(from) + 1;
  w.last = static_cast<long long>(n);
  return w;
}

// The sittings train and train-rl ended themselves: each prints "trained after T s ..." or
// "interrupted, checkpoint saved after T s ..." as its last line (app/src/commands/train*.cpp).
void read_sittings(const fs::path& log, TrainingRunSummary& r) {
  if (!fs::is_regular_file(log)) return;
  // "... after T s (code: interplay 0.1.0, commit 1234567890ab): ..." (logs written before the code
  // was named lack the part in parentheses).
  static const std::regex end_line(R"(^(trained|interrupted, checkpoint saved) after ([0-9]+(\.[0-9]*)?) s( \(code: interplay \S+, commit (\S+)\))?: )");
  std::istringstream in(sim::read_file(log));
  std::smatch m;
  for (std::string line; std::getline(in, line);)
    if (std::regex_search(line, m, end_line)) {
      ++r.sittings;
      r.wall_s += std::stod(m[2].str());
      r.sitting_s.push_back(std::stod(m[2].str()));
      if (!m[5].matched) continue;
      ++r.sittings_with_commit;
      if (std::find(r.commits.begin(), r.commits.end(), m[5].str()) == r.commits.end()) r.commits.push_back(m[5].str());
    }
}

// Every sitting's log starts with "machine: CPU, kernel set K, N cores; this run: ..." (core/log.cpp).
void read_machines(const fs::path& log, TrainingRunSummary& r) {
  if (!fs::is_regular_file(log)) return;
  std::istringstream in(sim::read_file(log));
  const std::string key = "] machine: ";
  for (std::string line; std::getline(in, line);) {
    const std::size_t at = line.find(key);
    if (at == std::string::npos) continue;
    const std::string m = line.substr(at + key.size());
    if (std::find(r.machines.begin(), r.machines.end(), m) == r.machines.end()) r.machines.push_back(m);
  }
}

TrainingRunSummary summarise(const ExperimentPlan& plan, const MethodRun& run, std::size_t s, const fs::path& out) {
  TrainingRunSummary r;
  r.method = run.id;
  r.label = run.label;
  r.seed = run.seeds[s];
  r.job_id = "train/" + run.id + "-" + run.seeds[s];
  r.dir = run.training[s];
  r.rl = run.rl;
  for (const ExperimentJob& j : plan.jobs)
    if (j.id == r.job_id) r.done = job_done(j);
  const fs::path config = r.dir / "config.yaml";
  r.started = fs::is_regular_file(config);
  r.running = folder_locked(r.dir);
  if (r.started) {
    if (r.rl) {
      learn::RlTrainConfig c;
      sim::load_yaml_file(sim::describe(c), config);
      r.planned_sim_steps = c.budget_steps;
    } else {
      learn::TrainConfig c;
      sim::load_yaml_file(sim::describe(c), config);
      r.planned_episodes = c.episodes;
    }
  }
  auto planner = read_csv_columns(r.dir / "planner_log.csv");
  const auto& success = planner["success"];
  const auto& collision = planner["collision"];
  r.episodes = static_cast<long long>(success.size());
  if (r.rl) {
    if (!planner["sim_steps"].empty()) r.sim_steps = static_cast<long long>(planner["sim_steps"].back());
    if (!planner["updates"].empty()) r.gradient_steps = static_cast<long long>(planner["updates"].back());
  } else {
    for (double t : planner["timesteps"]) r.sim_steps += static_cast<long long>(t);
  }
  r.early = window(success, collision, 0, 100);
  r.late = window(success, collision, success.size() > 100 ? success.size() - 100 : 0, success.size());
  if (!r.rl) {
    auto predictor = read_csv_columns(r.dir / "predictor_log.csv");
    const auto &steps = predictor["steps"], &ade = predictor["ADE"], &fde = predictor["FDE"];
    const std::size_t n = std::min({steps.size(), ade.size(), fde.size()});
    if (n > 0) {
      r.gradient_steps = static_cast<long long>(steps[n - 1]);
      const double from = steps[n - 1] - 1000.0;
      int k = 0;
      for (std::size_t i = 0; i < n; ++i)
        if (steps[i] > from) {
          r.final_ade += ade[i];
          r.final_fde += fde[i];
          ++k;
        }
      r.final_ade /= k;
      r.final_fde /= k;
      r.has_error = true;
    }
  }
  read_sittings(job_log_file(out, r.job_id), r);
  read_machines(r.dir / "interplay.log", r);
  return r;
}

std::string status_of(const TrainingRunSummary& r) {
  if (r.done) return "done";
  if (r.running) return "running";
  if (!r.started) return "not started";
  const bool complete = r.rl ? r.planned_sim_steps > 0 && r.sim_steps >= r.planned_sim_steps
                             : r.planned_episodes > 0 && r.episodes >= r.planned_episodes;
  return complete ? "trained (not yet marked done)" : "stopped";
}

std::string format(const char* f, double a, double b) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, a, b);
  return buf;
}

}  // namespace

std::vector<TrainingRunSummary> summarise_training(const ExperimentPlan& plan, const fs::path& out) {
  std::vector<TrainingRunSummary> runs;
  std::set<fs::path> seen;  // a method benched in two worlds (also_sumo) has one training per seed
  for (const MethodRun& run : plan.methods)
    for (std::size_t s = 0; s < run.training.size(); ++s)
      if (!run.training[s].empty() && seen.insert(run.training[s]).second) runs.push_back(summarise(plan, run, s, out));
  return runs;
}

TrainingLeft training_left(const std::vector<TrainingRunSummary>& runs) {
  // A run's length: episodes for the neural methods, simulator steps for the RL ones (their
  // budget is in steps).
  const auto done_units = [](const TrainingRunSummary& r) { return static_cast<double>(r.rl ? r.sim_steps : r.episodes); };
  const auto planned_units = [](const TrainingRunSummary& r) { return static_cast<double>(r.rl ? r.planned_sim_steps : r.planned_episodes); };
  struct Pace {
    double wall_s = 0.0, units = 0.0, planned = 0.0;
    int runs = 0;
  };
  std::map<std::string, Pace> paced;  // each method's finished runs, summed
  for (const auto& r : runs)
    if (r.done && r.wall_s > 0.0 && done_units(r) > 0.0) {
      Pace& p = paced[r.method];
      p.wall_s += r.wall_s;
      p.units += done_units(r);
      p.planned += planned_units(r);
      ++p.runs;
    }
  TrainingLeft left;
  for (const auto& r : runs) {
    if (r.done) continue;
    const auto it = paced.find(r.method);
    if (it == paced.end()) {
      if (std::find(left.no_pace.begin(), left.no_pace.end(), r.label) == left.no_pace.end()) left.no_pace.push_back(r.label);
      continue;
    }
    // A run not started yet has no configuration to read its length from: its method's finished runs' length.
    const Pace& p = it->second;
    const double planned = planned_units(r) > 0.0 ? planned_units(r) : p.planned / p.runs;
    left.seconds += std::max(0.0, planned - done_units(r)) * p.wall_s / p.units;
    ++left.runs;
  }
  return left;
}

nlohmann::json training_json(const std::vector<TrainingRunSummary>& runs) {
  nlohmann::json a = nlohmann::json::array();
  const auto win = [](const TrainingWindow& w) {
    return nlohmann::json{{"episodes", {w.first, w.last}}, {"success", w.success}, {"collision", w.collision}};
  };
  for (const auto& r : runs) {
    nlohmann::json j{{"method", r.method},
                     {"seed", r.seed},
                     {"job", r.job_id},
                     {"dir", r.dir.string()},
                     {"status", status_of(r)},
                     {"rl", r.rl},
                     {"episodes", r.episodes},
                     {"sim_steps", r.sim_steps},
                     {"gradient_steps", r.gradient_steps},
                     {"first_100", win(r.early)},
                     {"last_100", win(r.late)},
                     {"sittings_logged", r.sittings},
                     {"commits", r.commits},
                     {"sittings_with_commit", r.sittings_with_commit},
                     {"wall_s", r.wall_s},
                     {"sitting_s", r.sitting_s},
                     {"machines", r.machines}};
    if (r.rl) j["planned_sim_steps"] = r.planned_sim_steps;
    else j["planned_episodes"] = r.planned_episodes;
    if (r.has_error) j["final_error"] = {{"ade_m", r.final_ade}, {"fde_m", r.final_fde}};
    a.push_back(j);
  }
  return a;
}

std::string training_markdown(const std::vector<TrainingRunSummary>& runs) {
  std::ostringstream md;
  md << "| Run | status | episodes | simulator steps | gradient steps (RL: updates) | success: first 100 / last 100 episodes | collisions: first / last "
        "| final ADE / FDE | wall time (sittings) | code |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : runs) {
    md << "| " << r.label << ", " << r.seed << " | " << status_of(r) << " | " << r.episodes;
    if (!r.rl && r.planned_episodes > 0) md << " of " << r.planned_episodes;
    md << " | " << r.sim_steps;
    if (r.rl && r.planned_sim_steps > 0) md << " of " << r.planned_sim_steps;
    md << " | " << r.gradient_steps << " | ";
    if (r.episodes > 0)
      md << format("%.0f %% / %.0f %%", 100.0 * r.early.success, 100.0 * r.late.success) << " | "
         << format("%.0f %% / %.0f %%", 100.0 * r.early.collision, 100.0 * r.late.collision);
    else
      md << "– | –";
    md << " | " << (r.has_error ? format("%.2f m / %.2f m", r.final_ade, r.final_fde) : std::string("–")) << " | ";
    if (r.sittings > 0) md << format("%.0f s = %.1f h", r.wall_s, r.wall_s / 3600.0) << " (" << r.sittings << ")";
    else md << "not in this folder's logs";
    md << " | ";
    for (std::size_t k = 0; k < r.commits.size(); ++k) md << (k ? ", " : "") << r.commits[k];
    const int unnamed = r.sittings - r.sittings_with_commit;
    if (unnamed > 0) md << (r.commits.empty() ? "" : "; ") << unnamed << (unnamed == 1 ? " sitting" : " sittings") << " before the logs named it";
    else if (r.commits.empty()) md << "–";
    md << " |\n";
  }
  md << "\nFirst and last 100 episodes: the share of them that reached the goal and that collided (the training episodes, "
        "with their exploration). Gradient steps: the predictor's; an RL run counts its updates instead (SAC and TD3: one "
        "gradient step of the critics each; PPO: one per rollout, each n_epochs passes over its minibatches). "
        "Final ADE / FDE: the mean over the logged batches of the last 1000 gradient steps. "
        "Wall time: the sittings whose end the job log in logs/ records, summed. Code: the commits of the binaries "
        "that ran the sittings (\"-dirty\": built with uncommitted changes).\n";
  return md.str();
}

}  // namespace interplay::app
