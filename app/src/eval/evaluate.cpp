#include "eval/evaluate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <sstream>

#include "core/episodes.hpp"
#include "interplay/planner/candidates.hpp"
#include "interplay/planner/episode_runner.hpp"
#include "interplay/planner/planner.hpp"
#include "interplay/predictor/oracle.hpp"
#include "interplay/sim/scenario.hpp"
#include "view/plot.hpp"
#include "traffic/traffic_sets.hpp"

namespace interplay::app {

void FutureStats::merge(const FutureStats& o) {
  for (auto [a, b] : {std::pair{&ade_executed, &o.ade_executed}, {&fde_executed, &o.fde_executed}, {&miss_executed, &o.miss_executed},
                      {&ade_other, &o.ade_other}, {&fde_other, &o.fde_other}, {&miss_other, &o.miss_other},
                      {&reaction_error, &o.reaction_error}, {&true_change, &o.true_change}, {&predicted_change, &o.predicted_change}})
    a->merge(*b);
}

void CostStats::merge(const CostStats& o) {
  collision_error.merge(o.collision_error);
  ttc_error.merge(o.ttc_error);
  d2a_error.merge(o.d2a_error);
  candidates += o.candidates;
  truly_colliding += o.truly_colliding;
  false_safe += o.false_safe;
  false_alarm += o.false_alarm;
  cycles += o.cycles;
  choice_changed += o.choice_changed;
  choice_collides += o.choice_collides;
}

namespace {

constexpr int kSteps = sim::Prediction::kSteps;
constexpr std::size_t kScatterPerEpisode = 4000;

struct EpisodeEval {
  long cycles = 0, evaluated = 0;
  std::vector<PredictorEval> predictors;
  std::vector<CycleRecord> records;
  FailureCause failure;
  bool failed = false, reached = false;
};

double dist(const float* a, const float* b) { return std::hypot(static_cast<double>(a[0]) - b[0], static_cast<double>(a[1]) - b[1]); }

bool present_all(const sim::Rollout& r, std::size_t j) {
  for (const auto& s : r.tracks[j])
    if (!s) return false;
  return true;
}

// One predictor's futures at one cycle, against the true ones.
void evaluate_cycle(PredictorEval& pe, const sim::Prediction& pred, const planner::PlanResult& scored, const sim::Prediction& truth,
                    const planner::PlanResult& truth_scored, const std::vector<sim::Rollout>& real, const sim::Observation& obs,
                    int chosen, const std::vector<char>& interacting, const EvaluateConfig& cfg) {
  const int K = static_cast<int>(real.size());
  std::size_t j = 0;  // the slot's index among the followed agents
  for (int i = 0; i < sim::Prediction::kAgents; ++i) {
    if (obs.neighbor_ids[static_cast<std::size_t>(i)] < 0) continue;
    FutureStats& fs = interacting[static_cast<std::size_t>(i)] ? pe.interacting : pe.independent;
    for (int k = 0; k < K; ++k) {
      if (!present_all(real[static_cast<std::size_t>(k)], j)) continue;
      const float* p = pred.at(k, i);
      const float* q = truth.at(k, i);
      double sum = 0.0;
      for (int t = 0; t < kSteps; ++t) sum += dist(p + 3 * t, q + 3 * t);
      const double fde = dist(p + 3 * (kSteps - 1), q + 3 * (kSteps - 1));
      const bool executed = k == chosen;
      (executed ? fs.ade_executed : fs.ade_other).add(sum / kSteps);
      (executed ? fs.fde_executed : fs.fde_other).add(fde);
      (executed ? fs.miss_executed : fs.miss_other).add(fde > cfg.miss_m ? 1.0 : 0.0);
    }
    // The reaction: how the agent's future changes from the executed candidate to another.
    if (present_all(real[static_cast<std::size_t>(chosen)], j))
      for (int k = 0; k < K; ++k) {
        if (k == chosen || !present_all(real[static_cast<std::size_t>(k)], j)) continue;
        const float *pk = pred.at(k, i), *pc = pred.at(chosen, i), *qk = truth.at(k, i), *qc = truth.at(chosen, i);
        double err = 0.0, tr = 0.0, pr = 0.0;
        for (int t = 0; t < kSteps; ++t) {
          const double drx = static_cast<double>(qk[3 * t]) - qc[3 * t], dry = static_cast<double>(qk[3 * t + 1]) - qc[3 * t + 1];
          const double dpx = static_cast<double>(pk[3 * t]) - pc[3 * t], dpy = static_cast<double>(pk[3 * t + 1]) - pc[3 * t + 1];
          err += std::hypot(dpx - drx, dpy - dry);
          tr += std::hypot(drx, dry);
          pr += std::hypot(dpx, dpy);
        }
        fs.reaction_error.add(err / kSteps);
        fs.true_change.add(tr / kSteps);
        fs.predicted_change.add(pr / kSteps);
        if (pe.scatter.size() < kScatterPerEpisode) pe.scatter.emplace_back(static_cast<float>(tr / kSteps), static_cast<float>(pr / kSteps));
      }
    ++j;
  }
  CostStats& cs = pe.cost;
  for (int k = 0; k < K; ++k) {
    const planner::CostBreakdown &a = scored.costs[static_cast<std::size_t>(k)], &b = truth_scored.costs[static_cast<std::size_t>(k)];
    cs.collision_error.add(std::abs(a.collision - b.collision));
    cs.ttc_error.add(std::abs(a.time_to_collision - b.time_to_collision));
    cs.d2a_error.add(std::abs(a.distance_to_agents - b.distance_to_agents));
    const bool truly = real[static_cast<std::size_t>(k)].collides();
    ++cs.candidates;
    cs.truly_colliding += truly;
    cs.false_safe += a.collision == 0.0 && truly;
    cs.false_alarm += a.collision > 0.0 && !truly;
  }
  ++cs.cycles;
  cs.choice_changed += scored.chosen != truth_scored.chosen;
  cs.choice_collides += scored.chosen >= 0 && real[static_cast<std::size_t>(scored.chosen)].collides();
}

std::string predictor_label(const std::string& m) { return m == "oracle" ? "oracle (true futures)" : method_label(m); }

// Two model files of the same name (every training run writes model.ipred) are told apart by
// their folder.
std::string distinct_label(const std::vector<std::string>& methods, const std::string& m) {
  const std::string l = predictor_label(m);
  int same = 0;
  for (const std::string& o : methods) same += predictor_label(o) == l;
  if (same < 2 || m.rfind("neural:", 0) != 0) return l;
  const std::filesystem::path f(m.substr(7));
  return "neural (" + f.parent_path().filename().string() + "/" + f.filename().string() + ")";
}

ScenarioEval evaluate_scenario(const EvaluateConfig& cfg, const std::string& driver, const std::shared_ptr<const sim::Scenario>& sc) {
  const std::vector<std::uint64_t>& seeds = cfg.seeds;
  std::vector<EpisodeEval> evals(seeds.size());
  planner::EpisodeRunOptions opt;
  opt.workers = std::max(1, cfg.workers);  // the command resolves 0 to every core
  const int workers = planner::runner_workers(opt, seeds.size());
  // Each worker its own predictors (they keep per-call buffers), made on its first cycle.
  std::vector<std::vector<std::unique_ptr<sim::Predictor>>> mine(static_cast<std::size_t>(workers));
  const planner::PlannerParams params = [&] {
    planner::PlannerParams p = cfg.settings.driving.planner;
    p.exploration_epsilon = 0.0;
    return p;
  }();
  const double dt = sc->simulation.step_s;
  opt.on_cycle = [&](const sim::Episode& ep, const planner::PlanResult& r, const sim::Observation& obs, std::size_t k, int w) {
    EpisodeEval& e = evals[k];
    if (r.candidates.empty() || r.chosen < 0) return;
    std::vector<const sim::Trajectory*> exact;
    for (const planner::Candidate& c : r.candidates) exact.push_back(&c.trajectory);
    const std::vector<sim::Rollout> real = predictor::counterfactual_futures(ep, obs, exact);
    const sim::Prediction truth = predictor::to_prediction(real, obs);
    const planner::PlanResult truth_scored = planner::score_candidates(obs, ep.scenario(), r.candidates, truth, params, false);
    CycleRecord rec;
    rec.time_s = static_cast<double>(ep.log().ego_steps) * dt;
    rec.chosen_collides = real[static_cast<std::size_t>(r.chosen)].collides();
    rec.chosen_predicted_safe = r.costs[static_cast<std::size_t>(r.chosen)].collision == 0.0;
    rec.any_safe = std::any_of(real.begin(), real.end(), [](const sim::Rollout& x) { return !x.collides(); });
    rec.truth_choice_collides = truth_scored.chosen >= 0 && real[static_cast<std::size_t>(truth_scored.chosen)].collides();
    if (rec.truth_choice_collides) {
      for (const sim::AgentId id : real[static_cast<std::size_t>(truth_scored.chosen)].contacts)
        rec.truth_choice_unobserved |= std::find(obs.neighbor_ids.begin(), obs.neighbor_ids.end(), id) == obs.neighbor_ids.end();
      rec.truth_choice_flagged = truth_scored.costs[static_cast<std::size_t>(truth_scored.chosen)].collision > 0.0;
      const sim::Rollout& rr = real[static_cast<std::size_t>(truth_scored.chosen)];
      const auto& pts = r.candidates[static_cast<std::size_t>(truth_scored.chosen)].trajectory.points;
      for (int t = 0; t <= rr.first_contact && t < static_cast<int>(pts.size()); ++t)
        rec.truth_choice_tracking_m = std::max(rec.truth_choice_tracking_m,
                                               sim::distance(rr.ego[static_cast<std::size_t>(t)].pose.position,
                                                             sim::Vec2{pts[static_cast<std::size_t>(t)].x_m, pts[static_cast<std::size_t>(t)].y_m}));
    }
    e.records.push_back(rec);
    const bool evaluate = e.cycles % cfg.every == 0;
    ++e.cycles;
    if (!evaluate) return;
    ++e.evaluated;
    auto& preds = mine[static_cast<std::size_t>(w)];
    if (preds.empty())
      for (const std::string& m : cfg.predictors) preds.push_back(make_predictor(m));
    if (e.predictors.empty()) {
      e.predictors.resize(cfg.predictors.size() + 1);
      e.predictors[0].method = "oracle";
      for (std::size_t p = 0; p < cfg.predictors.size(); ++p) e.predictors[p + 1].method = cfg.predictors[p];
    }
    // An agent interacts with the ego when its true future depends on the ego's plan.
    std::vector<char> interacting(sim::Prediction::kAgents, 0);
    {
      std::size_t j = 0;
      const sim::Rollout& rc = real[static_cast<std::size_t>(r.chosen)];
      for (int i = 0; i < sim::Prediction::kAgents; ++i) {
        if (obs.neighbor_ids[static_cast<std::size_t>(i)] < 0) continue;
        double most = 0.0;
        if (present_all(rc, j))
          for (std::size_t kk = 0; kk < real.size(); ++kk) {
            if (!present_all(real[kk], j)) continue;
            for (int t = 0; t < kSteps; ++t)
              most = std::max(most, dist(truth.at(static_cast<int>(kk), i) + 3 * t, truth.at(r.chosen, i) + 3 * t));
          }
        interacting[static_cast<std::size_t>(i)] = most > cfg.interacting_m;
        ++j;
      }
    }
    evaluate_cycle(e.predictors[0], truth, truth_scored, truth, truth_scored, real, obs, r.chosen, interacting, cfg);
    const sim::PlanBatch batch = planner::to_plan_batch(r.candidates, obs.frame);
    for (std::size_t p = 0; p < preds.size(); ++p) {
      preds[p]->see_episode(ep);
      const sim::Prediction pred = preds[p]->predict(obs, batch);
      const planner::PlanResult scored = planner::score_candidates(obs, ep.scenario(), r.candidates, pred, params, false);
      evaluate_cycle(e.predictors[p + 1], pred, scored, truth, truth_scored, real, obs, r.chosen, interacting, cfg);
    }
  };
  opt.on_end = [&](const sim::Episode& ep, std::size_t k, int) {
    EpisodeEval& e = evals[k];
    e.reached = ep.log().outcome == sim::EpisodeEvent::kReachedGoal;
    if (!e.reached) {
      e.failed = true;
      e.failure = attribute_failure(e.records, ep.log().outcome, static_cast<double>(ep.log().ego_steps) * dt, cfg.window_s);
      e.failure.seed = ep.log().seed;
    }
  };
  DriverSpec spec;
  spec.kind = DriverSpec::Kind::kPlanner;
  spec.predictor = driver;
  spec.closed_loop = cfg.settings.driving;
  (void)planner::run_episodes(sc, seeds, cfg.settings.episode, spec.driver(), opt);

  ScenarioEval out;
  out.scenario = sc->name;
  out.predictors.resize(cfg.predictors.size() + 1);
  out.predictors[0].method = "oracle";
  for (std::size_t p = 0; p < cfg.predictors.size(); ++p) out.predictors[p + 1].method = cfg.predictors[p];
  for (PredictorEval& pe : out.predictors) pe.label = distinct_label(cfg.predictors, pe.method);
  std::vector<std::uint64_t> failed_seeds;
  for (const EpisodeEval& e : evals) {  // in seed order: the same sums for any worker count
    ++out.episodes;
    out.cycles += e.cycles;
    out.evaluated_cycles += e.evaluated;
    out.reached_goal += e.reached;
    for (std::size_t p = 0; p < e.predictors.size(); ++p) {
      PredictorEval& to = out.predictors[p];
      const PredictorEval& from = e.predictors[p];
      to.interacting.merge(from.interacting);
      to.independent.merge(from.independent);
      to.cost.merge(from.cost);
      for (const auto& xy : from.scatter)
        if (to.scatter.size() < cfg.scatter_points) to.scatter.push_back(xy);
    }
    if (e.failed) {
      out.failures.push_back(e.failure);
      failed_seeds.push_back(e.failure.seed);
    }
  }
  // What the oracle does from the same seeds: an upper bound per failure.
  if (driver != "oracle" && !failed_seeds.empty()) {
    DriverSpec oracle = spec;
    oracle.predictor = "oracle";
    planner::EpisodeRunOptions o;
    o.workers = opt.workers;
    const auto res = planner::run_episodes(sc, failed_seeds, cfg.settings.episode, oracle.driver(), o);
    for (std::size_t i = 0; i < res.size(); ++i) out.failures[i].oracle_outcome = sim::to_string(res[i].outcome);
  }
  return out;
}

const char* const kCauses[] = {"no_safe_candidate", "beyond_cycle", "cost", "prediction_miss", "prediction_alarm", "off_road", "timeout"};

std::string fmt(double v, int digits = 2) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}
std::string pct(double v) { return fmt(100.0 * v, 1) + " %"; }
std::string pct(long k, long n) { return n > 0 ? pct(static_cast<double>(k) / static_cast<double>(n)) : "–"; }

nlohmann::json mean_json(const MeanAcc& m) { return {{"mean", m.value()}, {"n", m.n}}; }

nlohmann::json future_json(const FutureStats& f) {
  return {{"executed", {{"ade_m", mean_json(f.ade_executed)}, {"fde_m", mean_json(f.fde_executed)}, {"miss_rate", mean_json(f.miss_executed)}}},
          {"other", {{"ade_m", mean_json(f.ade_other)}, {"fde_m", mean_json(f.fde_other)}, {"miss_rate", mean_json(f.miss_other)}}},
          {"reaction_error_m", mean_json(f.reaction_error)},
          {"true_change_m", mean_json(f.true_change)},
          {"predicted_change_m", mean_json(f.predicted_change)}};
}

}  // namespace

FailureCause attribute_failure(const std::vector<CycleRecord>& records, sim::EpisodeEvent outcome, double end_s, double window_s) {
  FailureCause f;
  f.outcome = sim::to_string(outcome);
  f.at_s = -1.0;
  if (outcome == sim::EpisodeEvent::kTimeout || outcome == sim::EpisodeEvent::kOffRoad) {
    f.cause = outcome == sim::EpisodeEvent::kTimeout ? "timeout" : "off_road";
    return f;
  }
  const CycleRecord* last_safe = nullptr;
  for (const CycleRecord& r : records)
    if (r.time_s >= end_s - window_s - 1e-9 && r.any_safe) last_safe = &r;
  if (!last_safe) {
    f.cause = "no_safe_candidate";
    return f;
  }
  f.at_s = last_safe->time_s;
  if (!last_safe->chosen_collides) f.cause = "beyond_cycle";
  else if (last_safe->truth_choice_collides) {
    f.cause = "cost";
    f.detail = last_safe->truth_choice_unobserved ? "unobserved" : last_safe->truth_choice_flagged ? "flagged" : "blind";
    f.tracking_m = last_safe->truth_choice_tracking_m;
  }
  else if (last_safe->chosen_predicted_safe) f.cause = "prediction_miss";
  else f.cause = "prediction_alarm";
  return f;
}

EvaluateResult run_evaluate(const EvaluateConfig& cfg, const std::function<void(const std::string&)>& progress) {
  if (cfg.seeds.empty()) throw std::runtime_error("evaluate: no seeds");
  if (cfg.every < 1) throw std::runtime_error("--every: expected a positive integer");
  for (const std::string& m : cfg.predictors) {
    if (m == "oracle") throw std::runtime_error("--predictor oracle: the oracle is always evaluated (its row is the true futures)");
    if (is_policy_method(m)) throw std::runtime_error("--predictor " + m + ": an RL policy predicts nothing");
    (void)make_predictor(m);  // a bad model fails now
  }
  for (const std::string& m : cfg.drivers) {
    if (is_policy_method(m)) throw std::runtime_error("--drive " + m + ": evaluate needs a planner's cycles (cvtr, oracle or a model)");
    (void)make_predictor(m);
  }
  EvaluateResult res;
  res.config = cfg;
  std::vector<std::shared_ptr<const sim::Scenario>> scenarios;
  for (const std::string& f : cfg.scenario_files)
    scenarios.push_back(std::make_shared<const sim::Scenario>(with_traffic_sets(sim::load_scenario(f), cfg.traffic_sets)));
  for (const std::string& d : cfg.drivers) {
    DriverEval de;
    de.method = d;
    de.label = distinct_label(cfg.drivers, d);
    for (const auto& sc : scenarios) {
      if (progress) progress(de.label + ", " + sc->name);
      de.scenarios.push_back(evaluate_scenario(cfg, d, sc));
    }
    res.drivers.push_back(std::move(de));
  }
  return res;
}

std::string evaluate_markdown(const EvaluateResult& r) {
  std::ostringstream o;
  const EvaluateConfig& c = r.config;
  o << "Counterfactual evaluation: " << c.seeds.size() << " seeds per scenario, predictors at every "
    << (c.every == 1 ? std::string("planning cycle") : std::to_string(c.every) + "th planning cycle")
    << "; true futures from forks of the world (the oracle's rollouts). An agent interacts with the ego when its true future differs by more than "
    << fmt(c.interacting_m, 1) << " m between two candidates; a miss is an FDE above " << fmt(c.miss_m, 1) << " m.\n";
  for (const std::string& a : c.traffic_sets) o << "Traffic: `--set " << a << "`\n";
  for (const DriverEval& d : r.drivers) {
    o << "\n## Driven by " << d.label << "\n\n";
    o << "### Futures (ADE / FDE in m, mean over the 3 s)\n\n";
    o << "| scenario | predictor | agents | executed ADE | FDE | miss | other candidates ADE | FDE | miss | reaction error | true change | predicted change |\n";
    o << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const ScenarioEval& s : d.scenarios)
      for (const PredictorEval& p : s.predictors)
        for (const auto& [cls, f] : {std::pair<const char*, const FutureStats*>{"interacting", &p.interacting}, {"independent", &p.independent}}) {
          o << "| " << s.scenario << " | " << p.label << " | " << cls << " (" << f->ade_other.n + f->ade_executed.n << ") | "
            << fmt(f->ade_executed.value()) << " | " << fmt(f->fde_executed.value()) << " | " << pct(f->miss_executed.value()) << " | "
            << fmt(f->ade_other.value()) << " | " << fmt(f->fde_other.value()) << " | " << pct(f->miss_other.value()) << " | "
            << fmt(f->reaction_error.value()) << " | " << fmt(f->true_change.value()) << " | " << fmt(f->predicted_change.value()) << " |\n";
        }
    o << "\n### The cost under each predictor's futures (against the true futures under the same cost)\n\n";
    o << "| scenario | predictor | cycles | collision feature error | TTC error | d2a error | truly colliding candidates | false safe | false alarm | choice changed | choice truly collides |\n";
    o << "|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const ScenarioEval& s : d.scenarios)
      for (const PredictorEval& p : s.predictors) {
        const CostStats& cs = p.cost;
        o << "| " << s.scenario << " | " << p.label << " | " << cs.cycles << " | " << fmt(cs.collision_error.value(), 3) << " | "
          << fmt(cs.ttc_error.value(), 3) << " | " << fmt(cs.d2a_error.value(), 3) << " | " << pct(cs.truly_colliding, cs.candidates) << " | "
          << pct(cs.false_safe, cs.truly_colliding) << " of those | " << pct(cs.false_alarm, cs.candidates - cs.truly_colliding)
          << " of the others | " << pct(cs.choice_changed, cs.cycles) << " | " << pct(cs.choice_collides, cs.cycles) << " |\n";
      }
    o << "\n### Failures and their causes\n\n| scenario | episodes | reached goal | failed |";
    for (const char* cause : kCauses) o << " " << cause << " |";
    o << " the oracle reaches the goal from the same seed |\n|---|---|---|---|";
    for (std::size_t k = 0; k < std::size(kCauses); ++k) o << "---|";
    o << "---|\n";
    for (const ScenarioEval& s : d.scenarios) {
      std::map<std::string, int> n;
      int oracle_ok = 0, oracle_runs = 0;
      for (const FailureCause& f : s.failures) {
        ++n[f.cause];
        if (!f.oracle_outcome.empty()) {
          ++oracle_runs;
          oracle_ok += f.oracle_outcome == "reached_goal";
        }
      }
      o << "| " << s.scenario << " | " << s.episodes << " | " << s.reached_goal << " | " << s.failures.size() << " |";
      for (const char* cause : kCauses) o << " " << n[cause] << " |";
      o << " " << (d.method == "oracle" ? std::string("(the driver)") : std::to_string(oracle_ok) + " of " + std::to_string(oracle_runs)) << " |\n";
    }
    o << "\nEach failure:";
    for (const ScenarioEval& s : d.scenarios)
      for (const FailureCause& f : s.failures)
        o << " " << s.scenario << " seed " << f.seed << " " << f.cause << (f.detail.empty() ? "" : " (" + f.detail + ", the ego " + fmt(f.tracking_m) + " m off the plan)") << (f.at_s >= 0 ? " (cycle at " + fmt(f.at_s, 1) + " s)" : "")
          << (f.oracle_outcome.empty() ? "" : ", oracle " + f.oracle_outcome) << ";";
    o << "\n";
  }
  o << "\nCauses: no_safe_candidate: no candidate's true future was free of contact at any cycle of the last " << fmt(c.window_s, 1)
    << " s (the candidate set or the world); beyond_cycle: at the last cycle that had a safe candidate the chosen one was safe for 3 s (the trap lay "
       "beyond the horizon); cost: the true futures under the same cost choose a colliding candidate too (unobserved: it hits a car that is not among the five neighbours any predictor sees; blind: the collision feature sees no contact in the true futures; flagged: every candidate was flagged); prediction_miss: the predictor called the chosen "
       "candidate collision-free and its true future collides; prediction_alarm: every candidate was predicted colliding (emergency braking) while one "
       "was truly safe.\n";
  return o.str();
}

nlohmann::json to_json(const EvaluateResult& r) {
  nlohmann::json j;
  const EvaluateConfig& c = r.config;
  j["config"] = {{"scenarios", c.scenario_files}, {"drivers", c.drivers}, {"predictors", c.predictors}, {"seeds", c.seeds.size()},
                 {"first_seed", c.seeds.front()}, {"every", c.every}, {"interacting_m", c.interacting_m}, {"miss_m", c.miss_m},
                 {"window_s", c.window_s}, {"traffic_sets", c.traffic_sets}};
  for (const DriverEval& d : r.drivers) {
    nlohmann::json jd{{"method", d.method}, {"label", d.label}};
    for (const ScenarioEval& s : d.scenarios) {
      nlohmann::json js{{"scenario", s.scenario}, {"episodes", s.episodes}, {"cycles", s.cycles}, {"evaluated_cycles", s.evaluated_cycles},
                        {"reached_goal", s.reached_goal}};
      for (const PredictorEval& p : s.predictors) {
        const CostStats& cs = p.cost;
        js["predictors"].push_back({{"method", p.method}, {"label", p.label}, {"interacting", future_json(p.interacting)},
                                    {"independent", future_json(p.independent)},
                                    {"cost", {{"collision_error", mean_json(cs.collision_error)}, {"ttc_error", mean_json(cs.ttc_error)},
                                              {"d2a_error", mean_json(cs.d2a_error)}, {"candidates", cs.candidates},
                                              {"truly_colliding", cs.truly_colliding}, {"false_safe", cs.false_safe},
                                              {"false_alarm", cs.false_alarm}, {"cycles", cs.cycles}, {"choice_changed", cs.choice_changed},
                                              {"choice_collides", cs.choice_collides}}}});
      }
      js["failures"] = nlohmann::json::array();
      for (const FailureCause& f : s.failures)
        js["failures"].push_back({{"seed", f.seed}, {"outcome", f.outcome}, {"cause", f.cause}, {"detail", f.detail}, {"tracking_m", f.tracking_m}, {"at_s", f.at_s}, {"oracle_outcome", f.oracle_outcome}});
      jd["scenarios"].push_back(js);
    }
    j["drivers"].push_back(jd);
  }
  return j;
}

void write_reaction_figure(const EvaluateResult& r, const std::filesystem::path& file) {
  if (r.drivers.empty()) return;
  std::vector<Series> series;
  double top = 1.0;
  const DriverEval& d = r.drivers.front();
  for (std::size_t p = 1; p < (d.scenarios.empty() ? 0 : d.scenarios.front().predictors.size()); ++p) {
    Series s;
    s.label = d.scenarios.front().predictors[p].label;
    s.markers = true;
    s.rgb = palette(p);
    for (const ScenarioEval& sc : d.scenarios)
      for (const auto& [x, y] : sc.predictors[p].scatter) {
        s.x.push_back(x);
        s.y.push_back(y);
        top = std::max({top, static_cast<double>(x), static_cast<double>(y)});
      }
    series.push_back(std::move(s));
  }
  top = std::min(top, 10.0);
  Series diag;
  diag.label = "a perfect reaction (predicted = true)";
  diag.x = {0.0, top};
  diag.y = {0.0, top};
  diag.rgb = {0.5, 0.5, 0.5};
  series.push_back(diag);
  PlotOptions o;
  o.title = "How an agent's future changes between two candidates (driven by " + d.label + ")";
  o.x_label = "true change (m, mean over 3 s)";
  o.y_label = "predicted change (m)";
  o.y_min = 0.0;
  o.y_max = top;
  o.width_px = 720;
  o.height_px = 520;
  plot_lines(series, o, file);
}

}  // namespace interplay::app
