#include "interplay/sim/files.hpp"
#include "eval/experiment.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "eval/bench.hpp"
#include "interplay/learn/online.hpp"
#include "interplay/learn/rl_train.hpp"
#include "interplay/predictor/json_read.hpp"
#include "view/fig6.hpp"
#include "core/output.hpp"
#include "view/plot.hpp"
#include "core/process.hpp"
#include "traffic/traffic_sets.hpp"
#include "eval/training_runs.hpp"
#include "eval/ship.hpp"
#include "eval/intervals.hpp"

namespace interplay::app {

namespace fs = std::filesystem;

namespace {


enum class Kind { kOurs, kNoInteraction, kNoExploration, kCvtr, kPpo, kSac, kTd3, kCounterfactual, kOracle, kRule };

struct MethodInfo {
  Kind kind;
  const char* id;
  const char* label;  ///< the paper's row name
};
constexpr MethodInfo kMethods[] = {{Kind::kOurs, "ours", "Ours"},
                                   {Kind::kNoInteraction, "no_interaction", "w/o interaction"},
                                   {Kind::kNoExploration, "no_exploration", "w/o exploration"},
                                   {Kind::kCvtr, "cvtr", "w/ CVTR"},
                                   {Kind::kPpo, "ppo", "PPO"},
                                   {Kind::kSac, "sac", "SAC"},
                                   {Kind::kTd3, "td3", "TD3"},
                                   {Kind::kCounterfactual, "counterfactual", "Ours + counterfactual data"},
                                   {Kind::kOracle, "oracle", "Oracle (privileged: true futures)"},
                                   {Kind::kRule, "rule", "Rule-based ego"}};

// Rows with nothing to train: CVTR, the oracle and the rule-based ego.
bool is_fixed_predictor(Kind k) { return k == Kind::kCvtr || k == Kind::kOracle || k == Kind::kRule; }

// The folder and id tag of the extra test set: "_seeds50-249".
std::string extra_tag(const std::string& seeds) {
  std::string t = "_seeds";
  for (char ch : seeds) t += ch == ',' ? '_' : ch;
  return t;
}

bool is_rl(Kind k) { return k == Kind::kPpo || k == Kind::kSac || k == Kind::kTd3; }

const MethodSpec* spec_of(const ExperimentConfig& c, Kind k) {
  switch (k) {
    case Kind::kOurs: return &c.ours;
    case Kind::kNoInteraction: return &c.no_interaction;
    case Kind::kNoExploration: return &c.no_exploration;
    case Kind::kPpo: return &c.ppo;
    case Kind::kSac: return &c.sac;
    case Kind::kTd3: return &c.td3;
    case Kind::kCounterfactual: return &c.counterfactual;
    case Kind::kCvtr:
    case Kind::kOracle:
    case Kind::kRule: return nullptr;
  }
  return nullptr;
}

std::string shell_quote(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-./=:,") == std::string::npos) return s;
  std::string o = "'";
  for (char ch : s) o += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return o + "'";
}

std::string command_line(const fs::path& self, const std::vector<std::string>& args) {
  std::string o = shell_quote(self.string());
  for (const auto& a : args) o += " " + shell_quote(a);
  return o;
}

// Each method's training configuration and fixed file, checked when the experiment is planned: a
// bad key in the SAC configuration would otherwise fail hours in, when that job starts.
void check_method_inputs(const ExperimentConfig& c) {
  for (const MethodInfo& m : kMethods) {
    const MethodSpec* spec = spec_of(c, m.kind);
    if (!spec || !spec->enabled) continue;
    const std::string key = std::string(m.id) + (spec->fixed.empty() ? ".config" : ".fixed");
    const std::string& file = spec->fixed.empty() ? spec->config : spec->fixed;
    if (file.empty()) continue;
    std::error_code ec;
    if (!fs::is_regular_file(file, ec))
      throw std::runtime_error(key + ": " + file + (fs::exists(file, ec) ? ": not a file" : ": no such file"));
    if (!spec->fixed.empty()) continue;  // bench checks the model or policy itself
    if (is_rl(m.kind)) {
      learn::RlTrainConfig t;
      sim::load_yaml_file(sim::describe(t), file);
    } else {
      learn::TrainConfig t;
      sim::load_yaml_file(sim::describe(t), file);
    }
  }
}

void check_traffic_sets(const ExperimentConfig& c) {
  if (c.traffic_sets.empty()) return;
  for (const std::string& a : c.traffic_sets)
    // world.KEY=VALUE too: the world a model was benchmarked in (world.ego_lane=centre before the retrain).
    if (!is_traffic_assignment(a) && a.rfind("world.", 0) != 0)
      throw std::runtime_error("traffic_sets: " + a + ": expected traffic.driver.KEY=VALUE, traffic.vehicle.KEY=VALUE or world.KEY=VALUE");
  // Bad keys and values fail here, not in the first bench job.
  (void)with_traffic_sets(sim::load_scenario(c.scenario_files.front()), c.traffic_sets);
  for (const MethodInfo& m : kMethods) {
    const MethodSpec* spec = spec_of(c, m.kind);
    if (!is_fixed_predictor(m.kind) && spec && spec->enabled && spec->fixed.empty())
      throw std::runtime_error(std::string("traffic_sets: apply to benches only, and ") + m.id +
                               " is trained (training reads the traffic from the scenario files: put the values there, or use a fixed model)");
  }
}

}  // namespace

namespace {
// A training job's position among training_seeds, from its id (train/<method>-seed<N>).
std::size_t seed_rank(const ExperimentConfig& c, const std::string& id) {
  const std::size_t at = id.rfind("-seed");
  if (at == std::string::npos) return 0;
  const int seed = std::stoi(id.substr(at + 5));
  const auto it = std::find(c.training_seeds.begin(), c.training_seeds.end(), seed);
  return static_cast<std::size_t>(it - c.training_seeds.begin());
}
}  // namespace

ExperimentPlan plan_experiment(const ExperimentConfig& c, const fs::path& out) {
  (void)parse_seed_list(c.test_seeds);  // a bad list fails here
  if (!c.extra_test_seeds.empty()) (void)parse_seed_list(c.extra_test_seeds);
  if (c.scenario_files.empty()) throw std::runtime_error("scenarios: the experiment needs at least one scenario");
  check_method_inputs(c);
  check_traffic_sets(c);
  ExperimentPlan plan;
  std::vector<ExperimentJob> train, bench, merge;
  for (const MethodInfo& m : kMethods) {
    const MethodSpec* spec = spec_of(c, m.kind);
    if (m.kind == Kind::kCvtr ? !c.cvtr : m.kind == Kind::kOracle ? !c.oracle : m.kind == Kind::kRule ? !c.rule : !spec->enabled) continue;
    // The oracle forks the interplay world: it has no other.
    const std::string world = world_name(m.kind == Kind::kCvtr ? c.cvtr_world : m.kind == Kind::kOracle || m.kind == Kind::kRule ? BenchWorld::kInterplay : spec->world);
    MethodRun run{m.id, world == "interplay" ? m.label : std::string(m.label) + " (" + world + " world)", {}, {}, {}, {}, is_rl(m.kind)};
    std::vector<std::string> train_ids;  // per seed ("" when fixed)
    std::vector<std::vector<std::string>> flags;  // per seed: the bench's method flags
    if (is_fixed_predictor(m.kind) || !spec->fixed.empty()) {
      run.seeds = {"fixed"};
      run.training = {fs::path()};
      train_ids = {""};
      if (m.kind == Kind::kRule) flags.push_back({"--rule"});
      else if (is_fixed_predictor(m.kind)) flags.push_back({"--predictor", m.id});
      else flags.push_back({is_rl(m.kind) ? "--policy" : "--model", spec->fixed});
      run.products.push_back(is_fixed_predictor(m.kind) ? std::string() : spec->fixed);
    } else {
      if (c.training_seeds.empty()) throw std::runtime_error("training_seeds: needed to train " + std::string(m.id));
      for (int seed : c.training_seeds) {
        const std::string label = "seed" + std::to_string(seed);
        const fs::path dir = out / "train" / (std::string(m.id) + "-" + label);
        ExperimentJob j;
        j.id = "train/" + std::string(m.id) + "-" + label;
        j.stage = "train";
        j.output = dir;
        if (is_rl(m.kind)) {
          j.args = {"train-rl", "--algo", m.kind == Kind::kPpo ? "ppo" : m.kind == Kind::kSac ? "sac" : "td3"};
          if (!spec->config.empty()) j.args.insert(j.args.end(), {"--config", spec->config});
          j.args.insert(j.args.end(), {"--set", "scenarios=" + yaml_flow_list(c.scenario_files), "--seed", std::to_string(seed)});
          if (c.rl_budget_steps > 0) j.args.insert(j.args.end(), {"--budget", std::to_string(c.rl_budget_steps)});
          j.args.insert(j.args.end(), {"-o", dir.string()});
          j.resume_args = {"train-rl", "--resume", dir.string()};
          flags.push_back({"--policy", (dir / "policy.pt").string()});
          run.products.push_back((dir / "policy.pt").string());
        } else {
          j.args = {"train"};
          j.args.insert(j.args.end(), c.scenario_files.begin(), c.scenario_files.end());
          if (!spec->config.empty()) j.args.insert(j.args.end(), {"--config", spec->config});
          j.args.insert(j.args.end(), {"--seed", std::to_string(seed), "--episodes", std::to_string(c.train_episodes)});
          if (m.kind == Kind::kNoInteraction) j.args.push_back("--no-interaction");
          if (m.kind == Kind::kNoExploration) j.args.push_back("--no-exploration");
          if (m.kind == Kind::kCounterfactual) j.args.insert(j.args.end(), {"--counterfactual", std::to_string(c.counterfactual_branches)});
          j.args.insert(j.args.end(), {"-o", dir.string()});
          j.resume_args = {"train", "--resume", dir.string()};
          flags.push_back({"--model", (dir / "model.ipred").string()});
          run.products.push_back((dir / "model.ipred").string());
        }
        train.push_back(j);
        train_ids.push_back(j.id);
        run.seeds.push_back(label);
        run.training.push_back(dir);
      }
    }
    // Bench shards and a merge per training seed, for one test set in one world; the returned run
    // reads them. `id` names the folders and jobs (the method's id, or a variant's).
    const auto add_benches = [&](MethodRun r, const std::string& seeds, const std::string& bench_world) {
      r.bench.clear();
      for (std::size_t s = 0; s < r.seeds.size(); ++s) {
        const fs::path merged = out / "bench" / (r.id + "-" + r.seeds[s]);
        ExperimentJob mj;
        mj.id = "merge/" + r.id + "-" + r.seeds[s];
        mj.stage = "merge";
        mj.output = merged;
        mj.args = {"bench-merge"};
        for (int i = 0; i < c.bench_shards; ++i) {
          const fs::path shard = merged / ("shard" + std::to_string(i));
          ExperimentJob bj;
          bj.id = "bench/" + r.id + "-" + r.seeds[s] + "/shard" + std::to_string(i);
          bj.stage = "bench";
          bj.output = shard;
          bj.args = {"bench"};
          bj.args.insert(bj.args.end(), c.scenario_files.begin(), c.scenario_files.end());
          bj.args.insert(bj.args.end(), flags[s].begin(), flags[s].end());
          bj.args.insert(bj.args.end(), {"--seeds", seeds, "--shard", std::to_string(i) + "/" + std::to_string(c.bench_shards)});
          for (const std::string& a : c.traffic_sets) bj.args.insert(bj.args.end(), {"--set", a});
          if (bench_world != "interplay") bj.args.insert(bj.args.end(), {"--world", bench_world});
          if (c.bench_workers > 0) bj.args.insert(bj.args.end(), {"--workers", std::to_string(c.bench_workers)});
          bj.args.insert(bj.args.end(), {"-o", shard.string()});
          if (!train_ids[s].empty()) bj.after = {train_ids[s]};
          mj.after.push_back(bj.id);
          bench.push_back(bj);
          mj.args.push_back((shard / "bench.json").string());
        }
        mj.args.insert(mj.args.end(), {"-o", merged.string()});
        merge.push_back(mj);
        r.bench.push_back(merged);
      }
      return r;
    };
    // The same method also in the SUMO world (`also_sumo`): its own rows, nothing trained again.
    const bool also_sumo = world == "interplay" && (m.kind == Kind::kCvtr ? c.cvtr_also_sumo : spec && spec->also_sumo);
    const auto sumo_variant = [&](MethodRun r) {
      r.id += "_sumo";
      r.label = std::string(m.label) + " (sumo world)";
      return r;
    };
    const MethodRun base = run;
    run = add_benches(base, c.test_seeds, world);
    if (also_sumo) plan.methods.push_back(add_benches(sumo_variant(base), c.test_seeds, "sumo"));
    if (!c.extra_test_seeds.empty()) {
      MethodRun extra = base;
      extra.id += extra_tag(c.extra_test_seeds);
      plan.extra_methods.push_back(add_benches(extra, c.extra_test_seeds, world));
      if (also_sumo) {
        MethodRun e = sumo_variant(base);
        e.id += extra_tag(c.extra_test_seeds);
        plan.extra_methods.push_back(add_benches(e, c.extra_test_seeds, "sumo"));
      }
    }
    plan.methods.insert(plan.methods.end() - (also_sumo ? 1 : 0), run);  // the method's own row before its SUMO one
  }
  if (plan.methods.empty()) throw std::runtime_error("the experiment has no enabled method");
  // Trainings seed by seed across methods (every method's seed 1, then seed 2, ...): a run cut
  // after some sittings has the first seeds of every method rather than every seed of the first.
  std::stable_sort(train.begin(), train.end(), [&](const ExperimentJob& a, const ExperimentJob& b) {
    return seed_rank(c, a.id) < seed_rank(c, b.id);
  });
  for (auto* stage : {&train, &bench, &merge}) plan.jobs.insert(plan.jobs.end(), stage->begin(), stage->end());
  return plan;
}

bool job_done(const ExperimentJob& j) { return fs::exists(j.output / kDoneMarker); }

bool run_jobs(const ExperimentPlan& plan, const fs::path& self, const fs::path& out, int parallel,
              const std::function<void(std::size_t, std::size_t, const ExperimentJob&, double)>& progress,
              const std::atomic<bool>* stop) {
  sim::make_folder(out / "logs");
  enum class State { kWaiting, kRunning, kDone };
  std::map<std::string, State> state;
  std::size_t total = plan.jobs.size(), done = 0;
  for (const auto& j : plan.jobs) {
    const bool d = job_done(j);
    state[j.id] = d ? State::kDone : State::kWaiting;
    done += d;
  }
  std::mutex mutex;
  std::condition_variable changed;
  std::size_t running = 0;
  std::string failure;
  const auto stopping = [&] { return stop && stop->load(); };
  // The first waiting job, in plan order, whose prerequisites have finished; benches and merges
  // before trainings, so that a finished training is benched (and its rows exist) before the next
  // training starts, not after every training of the experiment.
  const auto next_ready = [&]() -> const ExperimentJob* {
    for (const bool trainings : {false, true})
      for (const auto& j : plan.jobs) {
        if (state[j.id] != State::kWaiting || (j.stage == "train") != trainings) continue;
        if (std::all_of(j.after.begin(), j.after.end(), [&](const std::string& id) { return state[id] == State::kDone; })) return &j;
      }
    return nullptr;
  };
  const auto worker = [&] {
    std::unique_lock<std::mutex> lock(mutex);
    for (;;) {
      const ExperimentJob* job = nullptr;
      // Wakes on every finished job and, to notice a stop request, every 200 ms.
      changed.wait_for(lock, std::chrono::milliseconds(200), [&] {
        return !failure.empty() || stopping() || (job = next_ready()) != nullptr || running == 0;
      });
      if (!failure.empty() || stopping()) return;
      if (!job && !(job = next_ready())) {
        if (running == 0) return;  // nothing runs and nothing can start: finished
        continue;
      }
      const ExperimentJob& j = *job;
      state[j.id] = State::kRunning;
      ++running;
      lock.unlock();
      // An interrupted training run continues from its checkpoint.
      // (checkpoint.old/ is the complete one when a kill fell between the checkpoint's renames.)
      const bool resume = !j.resume_args.empty() && (fs::exists(j.output / "checkpoint" / "state.json") ||
                                                     fs::exists(j.output / "checkpoint.old" / "state.json"));
      std::vector<std::string> argv{self.string()};
      const auto& args = resume ? j.resume_args : j.args;
      argv.insert(argv.end(), args.begin(), args.end());
      const fs::path log = job_log_file(out, j.id);
      const auto t0 = std::chrono::steady_clock::now();
      // Appended: a resumed training's log keeps its earlier sittings.
      const int rc = run_program(argv, log, {}, true, stop);
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (rc == 0) {
        sim::make_folder(j.output);
        write_file((j.output / kDoneMarker).string(), command_line(self, args) + "\n");
      }
      lock.lock();
      --running;
      changed.notify_all();
      if (rc != 0) {
        state[j.id] = State::kWaiting;
        if (stopping()) return;  // stopped on request: no marker, and not a failure
        // 130 / 143: train and train-rl stopped by SIGINT / SIGTERM, checkpoint saved.
        const bool interrupted = rc == 130 || rc == 143;
        if (failure.empty())
          failure = j.id + (interrupted ? " was interrupted (exit " : " failed (exit ") + std::to_string(rc) + "): see " + log.string() +
                    (interrupted ? "; run the experiment again to continue it" : "");
        return;
      }
      state[j.id] = State::kDone;
      ++done;
      if (progress) progress(done, total, j, seconds);
    }
  };
  std::vector<std::thread> pool;
  for (int w = 1; w < std::max(1, parallel); ++w) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (!failure.empty()) throw std::runtime_error(failure);
  return !stopping() && done == total;
}

// ------------------------------------------------------------------------------------ report

namespace {

struct Cell {
  double success = 0.0, lo = 0.0, hi = 0.0, collision = 0.0, time_s = 0.0;
  bool has_time = false;
};

struct Row {
  std::string id, label;
  int seeds = 0;
  std::vector<Cell> scenarios;
  Cell overall;
  std::vector<double> overall_runs;  ///< each run's overall success
  int reached = 0, episodes = 0;     ///< of the first run, over every scenario
};

// A merged bench result of method `id`.
BenchResult load_bench(const fs::path& f, const std::string& id) {
  if (!fs::exists(f)) throw std::runtime_error(f.string() + ": missing (has the bench of " + id + " run?)");
  return bench_from_json(predictor::read_json_file(f), f.string());
}

Row row_of(const MethodRun& run, const std::vector<std::string>& scenario_names) {
  Row r{run.id, run.label, static_cast<int>(run.seeds.size()), {}, {}, {}, 0, 0};
  std::vector<BenchResult> results;
  for (const fs::path& dir : run.bench) results.push_back(load_bench(dir / "bench.json", run.id));
  std::vector<double> overall_per_seed(results.size(), 0.0);
  for (const std::string& sc : scenario_names) {
    Cell cell;
    std::vector<double> success, collision, times;
    int k = 0, n = 0;
    for (std::size_t s = 0; s < results.size(); ++s) {
      const OutcomeStats st = stats_of(results[s], results[s].config.methods.at(0), sc);
      success.push_back(st.success_rate());
      collision.push_back(st.collision_rate());
      if (st.reached > 0) times.push_back(st.mean_time_to_goal_s());
      overall_per_seed[s] += st.success_rate() / static_cast<double>(scenario_names.size());
      k += st.reached;
      n += st.episodes;
    }
    const auto [m, ci] = mean_interval(success);
    cell.success = m;
    std::tie(cell.lo, cell.hi) = results.size() > 1 ? ci : wilson_interval(k, n);
    cell.collision = mean_interval(collision).first;
    cell.has_time = !times.empty();
    if (cell.has_time) {
      for (double t : times) cell.time_s += t / static_cast<double>(times.size());
    }
    r.scenarios.push_back(cell);
  }
  const auto [m, ci] = mean_interval(overall_per_seed);
  r.overall.success = m;
  r.overall_runs = overall_per_seed;
  for (const std::string& sc : scenario_names) {
    const OutcomeStats st = stats_of(results[0], results[0].config.methods.at(0), sc);
    r.reached += st.reached;
    r.episodes += st.episodes;
  }
  std::tie(r.overall.lo, r.overall.hi) = results.size() > 1 ? ci : wilson_interval(r.reached, r.episodes);
  return r;
}

std::string pct(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f %%", 100.0 * x);
  return b;
}
std::string pct_ci(const Cell& c) {
  char b[64];
  std::snprintf(b, sizeof b, "%.1f %% [%.0f, %.0f]", 100.0 * c.success, 100.0 * c.lo, 100.0 * c.hi);
  return b;
}
std::string secs(const Cell& c) {
  if (!c.has_time) return "–";
  char b[32];
  std::snprintf(b, sizeof b, "%.1f s", c.time_s);
  return b;
}

// The paper's rows (Tables 1 and 2 of Huang et al. 2023), in its scenario order.
struct PaperRow {
  const char* label;
  double success[3];
  double second[3];  ///< Table 1: time (s, 0 = none); Table 2: collision rate
  double overall;
};
constexpr PaperRow kPaperTable1[] = {{"TD3", {0.06, 0.0, 0.12}, {13.5, 0.0, 22.5}, 0.06},
                                     {"SAC", {0.54, 0.0, 0.40}, {10.1, 0.0, 17.8}, 0.313},
                                     {"PPO", {0.76, 0.0, 0.98}, {15.1, 0.0, 27.2}, 0.58},
                                     {"Ours", {0.98, 1.0, 1.0}, {11.9, 14.3, 16.3}, 0.993}};
constexpr PaperRow kPaperTable2[] = {{"w/ CVTR", {0.78, 0.90, 0.94}, {0.22, 0.08, 0.06}, 0.873},
                                     {"w/o exploration", {0.94, 0.98, 0.98}, {0.04, 0.02, 0.02}, 0.967},
                                     {"w/o interaction", {0.94, 0.94, 1.0}, {0.04, 0.04, 0.0}, 0.96},
                                     {"Ours", {0.98, 1.0, 1.0}, {0.02, 0.0, 0.0}, 0.993}};

// The methods of the paper's rows, in their order.
const std::vector<std::string> kTable1Ids = {"td3", "sac", "ppo", "ours"};
const std::vector<std::string> kTable2Ids = {"cvtr", "no_exploration", "no_interaction", "ours"};

// The paper's overall success of a method, or a negative number where the paper has no row.
double paper_overall(const std::string& id) {
  for (std::size_t k = 0; k < kTable1Ids.size(); ++k)
    if (kTable1Ids[k] == id) return kPaperTable1[k].overall;
  for (std::size_t k = 0; k < kTable2Ids.size(); ++k)
    if (kTable2Ids[k] == id) return kPaperTable2[k].overall;
  return -1.0;
}

struct TableSpec {
  std::string name;
  std::vector<std::string> ids;  ///< rows in the paper's order
  bool time_column;              ///< Table 1: time; Table 2: collision
  const PaperRow* paper;
  std::size_t paper_rows;
};

std::vector<fs::path> write_table(const TableSpec& t, const std::vector<Row>& rows, const std::vector<std::string>& scenarios,
                                  const std::string& interval_note, const fs::path& out) {
  std::vector<const Row*> chosen;
  for (const auto& id : t.ids)
    for (const Row& r : rows)
      if (r.id == id) chosen.push_back(&r);
  if (chosen.empty()) return {};
  std::ostringstream md, csv;
  nlohmann::json j;
  md << "| Method |";
  for (const auto& sc : scenarios) md << " " << sc << " success | " << (t.time_column ? "time" : "collision") << " |";
  md << " Overall success |\n|---|";
  for (std::size_t k = 0; k < scenarios.size(); ++k) md << "---|---|";
  md << "---|\n";
  csv << "method,source,seeds";
  for (const auto& sc : scenarios) csv << "," << sc << "_success," << sc << "_success_lo," << sc << "_success_hi," << sc << "_collision," << sc << "_time_s";
  csv << ",overall_success,overall_lo,overall_hi\n";
  for (const Row* r : chosen) {
    md << "| " << r->label << " (interplay, " << r->seeds << (r->seeds == 1 ? " run" : " runs") << ") |";
    csv << r->id << ",interplay," << r->seeds;
    nlohmann::json jr{{"method", r->id}, {"label", r->label}, {"seeds", r->seeds}};
    for (std::size_t k = 0; k < scenarios.size(); ++k) {
      const Cell& c = r->scenarios[k];
      md << " " << pct_ci(c) << " | " << (t.time_column ? secs(c) : pct(c.collision)) << " |";
      csv << "," << c.success << "," << c.lo << "," << c.hi << "," << c.collision << "," << (c.has_time ? std::to_string(c.time_s) : "");
      jr["scenarios"][scenarios[k]] = {{"success", c.success}, {"interval", {c.lo, c.hi}}, {"collision", c.collision},
                                       {"time_to_goal_s", c.has_time ? nlohmann::json(c.time_s) : nlohmann::json()}};
    }
    md << " **" << pct_ci(r->overall) << "** |\n";
    csv << "," << r->overall.success << "," << r->overall.lo << "," << r->overall.hi << "\n";
    jr["overall"] = {{"success", r->overall.success}, {"interval", {r->overall.lo, r->overall.hi}}};
    j["rows"].push_back(jr);
  }
  // The paper's rows beside ours (its scenario order: intersection, merge, overtake).
  const bool paper_order = scenarios == std::vector<std::string>{"intersection", "merge", "overtake"};
  if (paper_order)
    for (std::size_t p = 0; p < t.paper_rows; ++p) {
      const PaperRow& pr = t.paper[p];
      md << "| " << pr.label << " (paper) |";
      for (int k = 0; k < 3; ++k) {
        char b[32];
        if (t.time_column) std::snprintf(b, sizeof b, pr.second[k] > 0 ? "%.1f s" : "–", pr.second[k]);
        else std::snprintf(b, sizeof b, "%.0f %%", 100.0 * pr.second[k]);
        md << " " << pct(pr.success[k]) << " | " << b << " |";
      }
      md << " " << pct(pr.overall) << " |\n";
      j["paper"].push_back({{"label", pr.label}, {"success", {pr.success[0], pr.success[1], pr.success[2]}},
                            {t.time_column ? "time_s" : "collision", {pr.second[0], pr.second[1], pr.second[2]}}, {"overall", pr.overall}});
    }
  md << "\nSuccess with its 95 % interval in brackets: " << interval_note << " Overall = the mean of the scenarios' success rates.\n";
  j["interval"] = interval_note;
  const fs::path base = out / t.name;
  write_file(base.string() + ".md", md.str());
  write_file(base.string() + ".csv", csv.str());
  write_file(base.string() + ".json", j.dump(2) + "\n");
  return {base.string() + ".md", base.string() + ".csv", base.string() + ".json"};
}

// Mean over seeds of a per-episode curve (cut to the shortest run).
Series mean_curve(const MethodRun& run, const std::string& file, const std::string& xcol, const std::string& ycol, bool cumulative_x,
                  std::size_t colour) {
  Series s{run.label, {}, {}, palette(colour), false, {}, {}};
  std::vector<std::vector<double>> xs, ys;
  for (const fs::path& dir : run.training) {
    if (dir.empty()) continue;
    auto cols = read_csv_columns(dir / file);
    if (cols[xcol].empty() || cols[ycol].empty()) continue;
    std::vector<double> x = cols[xcol];
    if (cumulative_x)
      for (std::size_t i = 1; i < x.size(); ++i) x[i] += x[i - 1];
    xs.push_back(x);
    ys.push_back(cols[ycol]);
  }
  if (xs.empty()) return s;
  std::size_t n = xs[0].size();
  for (const auto& v : xs) n = std::min(n, v.size());
  for (const auto& v : ys) n = std::min(n, v.size());
  // The mean over the training seeds, and with several a band from the lowest to the highest.
  for (std::size_t i = 0; i < n; ++i) {
    double x = 0.0, y = 0.0, lo = ys[0][i], hi = ys[0][i];
    for (std::size_t k = 0; k < xs.size(); ++k) {
      x += xs[k][i] / static_cast<double>(xs.size());
      y += ys[k][i] / static_cast<double>(ys.size());
      lo = std::min(lo, ys[k][i]);
      hi = std::max(hi, ys[k][i]);
    }
    s.x.push_back(x);
    s.y.push_back(y);
    if (ys.size() > 1) {
      s.lo.push_back(lo);
      s.hi.push_back(hi);
    }
  }
  if (ys.size() > 1) s.label += " (" + std::to_string(ys.size()) + " seeds)";
  return s;
}

}  // namespace

namespace {

// The rows of one test set benched so far. A report while the experiment is still going
// (--report-only between sittings) holds those and says which runs are not in it yet.
struct BenchedRows {
  std::vector<std::string> scenarios;
  std::vector<Row> rows;
  std::vector<std::string> missing;  ///< labels of runs not benched yet
};

BenchedRows benched_rows(const std::vector<MethodRun>& methods) {
  BenchedRows b;
  for (const MethodRun& run : methods) {
    MethodRun benched{run.id, run.label, {}, {}, {}, {}, run.rl};
    for (std::size_t s = 0; s < run.bench.size(); ++s)
      if (fs::exists(run.bench[s] / "bench.json")) {
        benched.seeds.push_back(run.seeds[s]);
        benched.bench.push_back(run.bench[s]);
        benched.training.push_back(run.training[s]);
        benched.products.push_back(run.products[s]);
      }
    if (benched.bench.size() < run.bench.size())
      b.missing.push_back(run.label + (benched.bench.empty() ? std::string()
                                                             : " (" + std::to_string(run.bench.size() - benched.bench.size()) + " of " +
                                                                   std::to_string(run.bench.size()) + " runs)"));
    if (benched.bench.empty()) continue;
    if (b.scenarios.empty()) b.scenarios = load_bench(benched.bench.front() / "bench.json", run.id).scenario_names;
    b.rows.push_back(row_of(benched, b.scenarios));
  }
  return b;
}

// Which runs are not in a table yet (empty when every run is).
std::string missing_note(const BenchedRows& b) {
  if (b.missing.empty()) return "";
  std::string note = " Not benched yet, so not in the tables:";
  for (std::size_t k = 0; k < b.missing.size(); ++k) note += (k ? ", " : " ") + b.missing[k];
  return note + ".";
}

// What the brackets of a table are, and which runs are not in it yet.
std::string interval_note(const BenchedRows& b) {
  const bool several = std::any_of(b.rows.begin(), b.rows.end(), [](const Row& r) { return r.seeds > 1; });
  // A t interval measures the spread over training seeds only: say so, or a zero-width interval
  // (every seed failing the same flows, common in overtake) reads as a bug.
  return (several ? "a t interval across the training runs for methods with several (it takes the test flows as given, so runs "
                    "that all score the same give it zero width), Wilson over the test flows for one run."
                  : "Wilson over the test flows (one run per method).") +
         missing_note(b);
}

// Tables 1 and 2 (and the worlds' and the counterfactual comparison's, where their rows exist)
// from the rows of one test set; `suffix` ends the file names ("" for the main test set).
std::vector<fs::path> write_tables(BenchedRows b, const std::string& suffix, const std::string& test_seeds, const fs::path& out) {
  const std::vector<std::string>& scenarios = b.scenarios;
  std::vector<Row>& rows = b.rows;
  std::string note = interval_note(b);
  std::vector<fs::path> files;
  // Nothing benched yet (a report between sittings): no tables, the training figures still.
  if (!rows.empty()) {
    // The extra test set's rows carry its tag in their ids; the tables match them without it.
    for (Row& r : rows)
      if (!suffix.empty() && r.id.size() > suffix.size() && r.id.compare(r.id.size() - suffix.size(), suffix.size(), suffix) == 0)
        r.id.resize(r.id.size() - suffix.size());
    if (!suffix.empty()) note += " Test flows: seeds " + test_seeds + ".";
    for (TableSpec t : {TableSpec{"table1", kTable1Ids, true, kPaperTable1, std::size(kPaperTable1)},
                               TableSpec{"table2", kTable2Ids, false, kPaperTable2, std::size(kPaperTable2)},
                               // The counterfactual comparison (docs/counterfactual.md): only where its rows exist.
                               TableSpec{"table_counterfactual", {"oracle", "cvtr", "ours", "counterfactual"}, false, kPaperTable2, std::size(kPaperTable2)},
                               // Methods benched in both worlds (also_sumo), side by side.
                               TableSpec{"table_worlds", {"cvtr", "cvtr_sumo", "no_interaction", "no_interaction_sumo", "ours", "ours_sumo"}, false,
                                         kPaperTable2, std::size(kPaperTable2)},
                               // Scenarios other than the paper's (configs/generalization.yaml): every row in one table.
                               TableSpec{"table_generalization", {"rule", "cvtr", "no_exploration", "no_interaction", "ours", "ppo", "sac", "td3"}, false,
                                         kPaperTable2, std::size(kPaperTable2)}}) {
      if (t.name == "table_generalization" && scenarios == std::vector<std::string>{"intersection", "merge", "overtake"}) continue;
      if (t.name == "table_counterfactual" &&
          std::none_of(rows.begin(), rows.end(), [](const Row& r) { return r.id == "oracle" || r.id == "counterfactual"; }))
        continue;
      if (t.name == "table_worlds" && std::none_of(rows.begin(), rows.end(), [](const Row& r) {
            return r.id.size() > 5 && r.id.compare(r.id.size() - 5, 5, "_sumo") == 0;
          }))
        continue;
      t.name += suffix;
      const auto f = write_table(t, rows, scenarios, note, out);
      files.insert(files.end(), f.begin(), f.end());
    }
  }
  return files;
}

// The order of the methods in the headline and findings tables.
const std::vector<std::string> kReportOrder = {"ours", "no_interaction", "no_exploration", "counterfactual", "oracle", "cvtr", "rule", "ppo", "sac", "td3"};

// A row of one test set by its id.
const Row* find_row(const BenchedRows& b, const std::string& id) {
  for (const Row& r : b.rows)
    if (r.id == id) return &r;
  return nullptr;
}

// The columns of the headline and findings tables: each test set and world benched. A column's
// row of method `id` is `id + id_suffix` in `rows`.
struct Column {
  std::string title, id_suffix;
  const BenchedRows* rows;
};

std::vector<Column> result_columns(const BenchedRows& main_rows, const BenchedRows& extra_rows, const ExperimentConfig& config) {
  const std::string tag = extra_tag(config.extra_test_seeds);
  std::vector<Column> columns{{"seeds " + config.test_seeds, "", &main_rows}};
  if (!extra_rows.rows.empty()) columns.push_back({"seeds " + config.extra_test_seeds, tag, &extra_rows});
  const auto has_sumo = [](const BenchedRows& b) {
    return std::any_of(b.rows.begin(), b.rows.end(), [](const Row& r) { return r.id.find("_sumo") != std::string::npos; });
  };
  if (has_sumo(main_rows)) columns.push_back({"SUMO world, seeds " + config.test_seeds, "_sumo", &main_rows});
  if (has_sumo(extra_rows)) columns.push_back({"SUMO world, seeds " + config.extra_test_seeds, "_sumo" + tag, &extra_rows});
  return columns;
}

// A Markdown table's header and rule: the leading titles, a title per column, "paper" if asked.
std::string header_lines(const std::vector<std::string>& leading, const std::vector<Column>& columns, bool paper) {
  std::vector<std::string> titles = leading;
  for (const Column& c : columns) titles.push_back(c.title);
  if (paper) titles.push_back("paper");
  std::string head = "|", rule = "|";
  for (const std::string& t : titles) {
    head += " " + t + " |";
    rule += "---|";
  }
  return head + "\n" + rule + "\n";
}

bool paper_scenarios(const BenchedRows& b) { return b.scenarios == std::vector<std::string>{"intersection", "merge", "overtake"}; }

// Both test sets' rows together, for the notes under the tables that span them.
BenchedRows combined(const BenchedRows& main_rows, const BenchedRows& extra_rows, const ExperimentConfig& config) {
  BenchedRows both = main_rows;
  for (const std::string& m : extra_rows.missing) both.missing.push_back(m + " on seeds " + config.extra_test_seeds);
  both.rows.insert(both.rows.end(), extra_rows.rows.begin(), extra_rows.rows.end());
  return both;
}

// The README's headline table: each method's overall success on every test set and world benched,
// beside the paper's, one row per method (the per-scenario figures are in Tables 1 and 2).
std::vector<fs::path> write_headline(const BenchedRows& main_rows, const BenchedRows& extra_rows, const ExperimentConfig& config,
                                     const fs::path& out) {
  if (main_rows.rows.empty()) return {};
  const std::vector<Column> columns = result_columns(main_rows, extra_rows, config);
  // The paper's figures only beside its own scenarios.
  const bool paper = paper_scenarios(main_rows);
  std::ostringstream md;
  nlohmann::json j;
  md << header_lines({"Method", "runs"}, columns, paper);
  for (const std::string& id : kReportOrder) {
    const Row* base = find_row(main_rows, id);
    if (!base) continue;
    md << "| " << base->label << " | " << base->seeds << " |";
    nlohmann::json jr{{"method", id}, {"label", base->label}, {"runs", base->seeds}};
    for (const Column& c : columns) {
      const Row* r = find_row(*c.rows, id + c.id_suffix);
      if (!r) {
        md << " – |";
        continue;
      }
      md << " " << pct_ci(r->overall);
      if (r->seeds != base->seeds) md << " (" << r->seeds << (r->seeds == 1 ? " run)" : " runs)");
      md << " |";
      jr["columns"][c.title] = {{"success", r->overall.success}, {"interval", {r->overall.lo, r->overall.hi}}, {"runs", r->seeds}};
    }
    if (paper) {
      const double p = paper_overall(id);
      md << " " << (p < 0.0 ? std::string("–") : pct(p)) << " |";
      jr["paper"] = p < 0.0 ? nlohmann::json() : nlohmann::json(p);
    }
    md << "\n";
    j["rows"].push_back(jr);
  }
  const std::string note = interval_note(combined(main_rows, extra_rows, config));
  md << "\nOverall success (the mean of the scenarios' success rates) with its 95 % interval in brackets: " << note << "\n";
  j["interval"] = note;
  write_file((out / "headline.md").string(), md.str());
  write_file((out / "headline.json").string(), j.dump(2) + "\n");
  return {out / "headline.md", out / "headline.json"};
}

// The paper's findings as differences: ours' overall success minus each other method's, in points,
// with a 95 % interval, on every test set and world benched, beside the paper's difference.
std::vector<fs::path> write_findings(const BenchedRows& main_rows, const BenchedRows& extra_rows, const ExperimentConfig& config,
                                     const fs::path& out) {
  if (!find_row(main_rows, "ours")) return {};
  const std::vector<Column> columns = result_columns(main_rows, extra_rows, config);
  const bool paper = paper_scenarios(main_rows);
  std::ostringstream md;
  nlohmann::json j;
  md << header_lines({"Ours minus"}, columns, paper);
  const auto points = [](double x) {
    char b[32];
    std::snprintf(b, sizeof b, "%+.1f", 100.0 * x);
    return std::string(b);
  };
  bool any = false;
  for (const std::string& id : kReportOrder) {
    const Row* other = id == "ours" ? nullptr : find_row(main_rows, id);
    if (!other) continue;
    any = true;
    md << "| " << other->label << " |";
    nlohmann::json jr{{"method", id}, {"label", other->label}};
    for (const Column& c : columns) {
      const Row* a = find_row(*c.rows, "ours" + c.id_suffix);
      const Row* b = find_row(*c.rows, id + c.id_suffix);
      if (!a || !b) {
        md << " – |";
        continue;
      }
      Difference d = a->seeds > 1 || b->seeds > 1 ? welch_difference(a->overall_runs, b->overall_runs)
                                                  : newcombe_difference(a->reached, a->episodes, b->reached, b->episodes);
      d.lo = std::max(d.lo, -1.0);  // a difference of two rates
      d.hi = std::min(d.hi, 1.0);
      md << " " << points(d.value) << " [" << points(d.lo) << ", " << points(d.hi) << "]";
      // A trained method with one run beside several (a report between sittings) is taken as
      // fixed too, which leaves its training spread out: the cell says so.
      const bool fixed_method = id == "cvtr" || id == "rule" || id == "oracle";
      if (!fixed_method && (a->seeds == 1) != (b->seeds == 1)) md << " (" << a->seeds << " vs " << b->seeds << " runs)";
      md << " |";
      jr["columns"][c.title] = {{"difference", d.value}, {"interval", {d.lo, d.hi}}, {"runs", {a->seeds, b->seeds}}};
    }
    if (paper) {
      const double p = paper_overall(id);
      md << " " << (p < 0.0 ? std::string("–") : points(paper_overall("ours") - p)) << " |";
      jr["paper"] = p < 0.0 ? nlohmann::json() : nlohmann::json(paper_overall("ours") - p);
    }
    md << "\n";
    j["rows"].push_back(jr);
  }
  if (!any) return {};
  const std::string how =
      "Ours' overall success minus the method's, in points, with its 95 % interval in brackets: Welch's t interval across the "
      "training runs (degrees of freedom rounded down) where either method has several, a method with one run taken as fixed "
      "(CVTR's result does not depend on a training seed); Newcombe's interval from the two Wilson intervals where both have "
      "one run, which treats the two methods' episodes as independent though they drive the same test flows (so it is if anything "
      "too wide). The t intervals take the test flows as given: they measure the spread over training seeds.";
  md << "\n" << how << missing_note(combined(main_rows, extra_rows, config)) << "\n";
  j["interval"] = how;
  write_file((out / "findings.md").string(), md.str());
  write_file((out / "findings.json").string(), j.dump(2) + "\n");
  return {out / "findings.md", out / "findings.json"};
}

}  // namespace

std::vector<fs::path> write_report(const ExperimentPlan& plan, const ExperimentConfig& config, const fs::path& out) {
  const BenchedRows main_rows = benched_rows(plan.methods);
  const BenchedRows extra_rows = plan.extra_methods.empty() ? BenchedRows{} : benched_rows(plan.extra_methods);
  std::vector<fs::path> files = write_tables(main_rows, "", config.test_seeds, out);
  if (!plan.extra_methods.empty()) {
    const auto f = write_tables(extra_rows, extra_tag(config.extra_test_seeds), config.extra_test_seeds, out);
    files.insert(files.end(), f.begin(), f.end());
  }
  for (const auto& f : {write_headline(main_rows, extra_rows, config, out), write_findings(main_rows, extra_rows, config, out)})
    files.insert(files.end(), f.begin(), f.end());
  // Figure 5: (a) success over training, RL against ours; (b) the ablations; (c) ADE and FDE.
  const auto run_of = [&](const std::string& id) -> const MethodRun* {
    for (const MethodRun& r : plan.methods)
      if (r.id == id) return &r;
    return nullptr;
  };
  const auto figure = [&](const std::string& name, const std::vector<Series>& series, PlotOptions o) {
    std::vector<Series> kept;
    for (const Series& s : series)
      if (!s.x.empty()) kept.push_back(s);
    if (kept.empty()) return;
    for (const char* ext : {".svg", ".png"}) {
      plot_lines(kept, o, out / (name + ext));
      files.push_back(out / (name + ext));
    }
  };
  std::vector<Series> a_ep, a_steps, b_ep, c_ade;
  std::size_t colour = 0;
  for (const char* id : {"ours", "ppo", "sac", "td3"})
    if (const MethodRun* r = run_of(id)) {
      const bool rl = std::string(id) != "ours";
      a_ep.push_back(mean_curve(*r, "planner_log.csv", "episodes", "success_rate", false, colour));
      a_steps.push_back(rl ? mean_curve(*r, "planner_log.csv", "sim_steps", "success_rate", false, colour)
                           : mean_curve(*r, "planner_log.csv", "timesteps", "success_rate", true, colour));
      ++colour;
    }
  colour = 0;
  for (const char* id : {"ours", "no_interaction", "no_exploration", "counterfactual"})
    if (const MethodRun* r = run_of(id)) b_ep.push_back(mean_curve(*r, "planner_log.csv", "episodes", "success_rate", false, colour++));
  colour = 0;
  for (const char* id : {"ours", "no_interaction", "counterfactual"})
    if (const MethodRun* r = run_of(id)) {
      Series ade = mean_curve(*r, "predictor_log.csv", "steps", "ADE", false, colour), fde = mean_curve(*r, "predictor_log.csv", "steps", "FDE", false, colour + 1);
      ade.label += " ADE";
      fde.label += " FDE";
      c_ade.push_back(ade);
      c_ade.push_back(fde);
      colour += 2;
    }
  figure("fig5a", a_ep, {"Success rate over training (last 60 episodes)", "episodes", "success rate", 0.0, 1.0, false, 640, 400});
  figure("fig5a_steps", a_steps, {"Success rate over training (last 60 episodes)", "simulator steps", "success rate", 0.0, 1.0, false, 640, 400});
  figure("fig5b", b_ep, {"Ablations: success rate over training", "episodes", "success rate", 0.0, 1.0, false, 640, 400});
  figure("fig5c", c_ade, {"Prediction error over training", "gradient steps", "metres (log scale)", 0.0, 0.0, true, 640, 400});
  const auto training = summarise_training(plan, out);
  if (!training.empty()) {
    write_file((out / "training.md").string(), training_markdown(training));
    write_file((out / "training.json").string(), training_json(training).dump(2) + "\n");
    files.insert(files.end(), {out / "training.md", out / "training.json"});
  }
  const auto choices = shipping_choices(plan);
  if (!choices.empty()) {
    write_file((out / "shipping.md").string(), shipping_markdown(choices));
    write_file((out / "shipping.json").string(), shipping_json(choices).dump(2) + "\n");
    files.insert(files.end(), {out / "shipping.md", out / "shipping.json"});
  }
  // Figure 6 from the model that is shipped: a fixed one, or the seed the shipping rule picks once
  // every seed is trained (never a model still in training). A results export without weights has
  // no model file, so no Figure 6.
  const auto shipped = [&](const MethodRun* r) -> std::string {
    if (!r || r->products.empty()) return "";
    std::string file;
    if (r->training.front().empty()) file = r->products.front();
    for (const auto& c : choices)
      if (c.method == r->id && c.shipped >= 0) file = c.product.string();
    return !file.empty() && fs::is_regular_file(file) ? file : "";
  };
  const std::string ours = shipped(run_of("ours")), plain = shipped(run_of("no_interaction"));
  if (!ours.empty()) {
    const auto f6 = write_fig6(config.scenario_files, ours, plain, out);
    files.insert(files.end(), f6.begin(), f6.end());
  }
  return files;
}

std::vector<fs::path> write_slurm(const ExperimentPlan& plan, const fs::path& self, const fs::path& config_file, const fs::path& out,
                                  const fs::path& dir) {
  sim::make_folder(dir);
  sim::make_folder(out / "logs");
  std::vector<fs::path> files;
  std::vector<std::string> stages;
  for (const char* stage : {"train", "bench", "merge"}) {
    std::vector<const ExperimentJob*> jobs;
    for (const auto& j : plan.jobs)
      if (j.stage == stage) jobs.push_back(&j);
    if (jobs.empty()) continue;
    std::ostringstream o;
    o << "#!/usr/bin/env bash\n# interplay experiment: the " << stage << " jobs as one Slurm job array; each task is one interplay command.\n"
      << "#SBATCH --job-name=interplay-" << stage << "\n#SBATCH --chdir=" << fs::current_path().string() << "\n#SBATCH --array=0-"
      << jobs.size() - 1 << "\n#SBATCH --output="
      << (out / "logs" / (std::string("slurm-") + stage + "-%a.log")).string() << "\nset -euo pipefail\n"
      << "case \"$SLURM_ARRAY_TASK_ID\" in\n";
    for (std::size_t k = 0; k < jobs.size(); ++k) {
      const ExperimentJob& j = *jobs[k];
      const std::string marker = shell_quote((j.output / kDoneMarker).string());
      o << "  " << k << ")  # " << j.id << "\n    [ -e " << marker << " ] && exit 0\n";
      if (!j.resume_args.empty())
        o << "    if [ -e " << shell_quote((j.output / "checkpoint" / "state.json").string()) << " ] || [ -e "
          << shell_quote((j.output / "checkpoint.old" / "state.json").string()) << " ]; then " << command_line(self, j.resume_args)
          << "; else " << command_line(self, j.args) << "; fi\n";
      else
        o << "    " << command_line(self, j.args) << "\n";
      o << "    mkdir -p " << shell_quote(j.output.string()) << " && echo done > " << marker << " ;;\n";
    }
    o << "esac\n";
    const fs::path f = dir / (std::string(stage) + ".sbatch");
    write_file(f.string(), o.str());
    fs::permissions(f, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add);
    files.push_back(f);
    stages.push_back(stage);
  }
  std::ostringstream r;
  r << "#!/usr/bin/env bash\n# interplay experiment: the tables and figures once every job has finished.\n#SBATCH --job-name=interplay-report\n#SBATCH --chdir="
    << fs::current_path().string() << "\n#SBATCH --output="
    << (out / "logs" / "slurm-report.log").string() << "\nset -euo pipefail\n"
    << command_line(self, {"experiment", config_file.string(), "-o", out.string(), "--report-only"}) << "\n";
  write_file((dir / "report.sbatch").string(), r.str());
  files.push_back(dir / "report.sbatch");
  stages.push_back("report");
  std::ostringstream s;
  s << "#!/usr/bin/env bash\n# Submits the experiment's stages in order, each after the previous one succeeded.\nset -euo pipefail\ncd \"$(dirname \"$0\")\"\n"
    << "dep=\"\"\n";
  for (const auto& st : stages)
    s << "id=$(sbatch --parsable ${dep:+--dependency=afterok:$dep} " << st << ".sbatch)\necho \"" << st << ": job $id\"\ndep=\"${id%%;*}\"\n";
  write_file((dir / "submit.sh").string(), s.str());
  fs::permissions(dir / "submit.sh", fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add);
  files.push_back(dir / "submit.sh");
  return files;
}

}  // namespace interplay::app
