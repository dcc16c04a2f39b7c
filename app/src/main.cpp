// interplay: one binary for the users' habits: validate and render scenario files, run them,
// benchmark. This file only wires command-line options to library calls.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <map>
#include <thread>
#include <iostream>
#include <nlohmann/json.hpp>

#include "interplay/sim/config_error.hpp"
#include "interplay/sim/scenario.hpp"
#include <malloc.h>
#include <unistd.h>

#include <chrono>
#include <fstream>

#include <atomic>
#include <csignal>

#include "bench.hpp"
#include "interplay/learn/benchmark.hpp"
#include "interplay/learn/online.hpp"
#include "episodes.hpp"
#include "interplay/planner/candidates.hpp"
#include "interplay/predictor/benchmark.hpp"
#include "interplay/predictor/neural.hpp"
#include "interplay/planner/cost.hpp"
#include "interplay/sim/ego_driver.hpp"
#include "interplay/sim/observation.hpp"
#include "follow.hpp"
#include "interplay/sim/rng.hpp"
#include "perf.hpp"
#include "render.hpp"
#include "summary.hpp"

namespace {

using namespace interplay;

void print(const nlohmann::json& j) { std::cout << j.dump(2) << "\n"; }

int cmd_validate(const std::string& file, bool json, bool params) {
  const sim::Scenario sc = sim::load_scenario(file);
  if (json) {
    nlohmann::json j = app::summary_json(sc);
    if (params) j["parameters_yaml"] = sim::dump_parameters(sc);
    print(j);
  } else {
    std::cout << app::summary_text(sc);
    if (params) std::cout << "parameters (defaults with this file's overrides):\n" << sim::dump_parameters(sc);
  }
  return 0;
}

int cmd_render(const std::string& file, const std::string& out, const app::RenderOptions& opts, bool json) {
  const sim::Scenario sc = sim::load_scenario(file);
  app::render_scenario(sc, opts, out);
  if (json) print({{"scenario", sc.name}, {"picture", out}});
  else std::cout << "wrote " << out << "\n";
  return 0;
}

struct RunArgs {
  std::string file;
  std::uint64_t seed = 0;
  int episodes = 1;
  int workers = 0;
  std::string render_out;
  std::string frames_dir;
  int frame_every = 5;
  std::string execution = "bicycle";
  std::string scheme = "ballistic";
  std::string driver = "planner";
  std::string predictor = "neural";
  int replan_every = 5;
  std::string model;
  std::string device = "cpu";
  long render_at = -1;
  bool json = false;
};

sim::EpisodeParams episode_params(const RunArgs& r) {
  sim::EpisodeParams p;
  p.execution.mode = r.execution == "target-pose" ? sim::EgoExecutionParams::Mode::kTargetPose
                                                  : sim::EgoExecutionParams::Mode::kBicycle;
  p.world.scheme = r.scheme == "euler" ? sim::UpdateScheme::kEuler : sim::UpdateScheme::kBallistic;
  return p;
}

int default_workers() { return std::max(1u, std::thread::hardware_concurrency()); }

// The shipped model: models/interplay.ipred from the working directory, else from the source tree
// the binary was built from.
std::string default_model() {
  const std::filesystem::path rel = "models/interplay.ipred";
  if (std::filesystem::exists(rel)) return rel.string();
  return (std::filesystem::path(INTERPLAY_SOURCE_DIR) / rel).string();
}

int cmd_run(const RunArgs& r, app::RenderOptions opts) {
  auto sc = std::make_shared<const sim::Scenario>(sim::load_scenario(r.file));
  std::vector<std::uint64_t> seeds;
  for (int k = 0; k < r.episodes; ++k) seeds.push_back(r.seed + static_cast<std::uint64_t>(k));
  sim::EpisodeLog first;
  std::vector<app::PlanTrace> traces;
  app::DriverSpec driver;
  driver.kind = r.driver == "rule" ? app::DriverSpec::Kind::kRuleBased : app::DriverSpec::Kind::kPlanner;
  driver.predictor = r.predictor == "neural" ? "neural:" + (r.model.empty() ? default_model() : r.model) : r.predictor;
  driver.device = r.device;
  driver.closed_loop.replan_every = r.replan_every;
  const auto results = app::run_episodes(sc, seeds, r.workers > 0 ? r.workers : default_workers(), episode_params(r),
                                         driver, &first, 0, &traces);
  // The frame to draw: `--at` ego steps after its appearance, or the last one.
  auto frame_at = [&](long step) {
    const long f = first.ego_first_frame + std::max(0L, step);
    return static_cast<std::size_t>(std::min<long>(f, static_cast<long>(first.frames.size()) - 1));
  };
  auto with_trace = [&](std::size_t frame, app::RenderOptions base) {
    const app::PlanTrace* best = nullptr;
    for (const auto& t : traces)
      if (t.frame <= frame) best = &t;
    if (best) app::add_plan_trace(*best, base);
    return base;
  };
  if (!r.render_out.empty()) {
    const std::size_t frame = r.render_at >= 0 ? frame_at(r.render_at) : first.frames.size() - 1;
    app::RenderOptions o = app::scene_from_log(first, frame, with_trace(frame, opts));
    o.subtitle = "seed " + std::to_string(first.seed) + ", step " + std::to_string(frame - first.ego_first_frame) + ": " +
                 sim::to_string(first.outcome) + " after " + std::to_string(first.ego_steps) + " steps (" + driver.label() + ")";
    app::render_scenario(*sc, o, r.render_out);
  }
  if (!r.frames_dir.empty()) {
    std::filesystem::create_directories(r.frames_dir);
    int n = 0;
    for (std::size_t k = static_cast<std::size_t>(std::max(0L, first.ego_first_frame)); k < first.frames.size();
         k += static_cast<std::size_t>(r.frame_every)) {
      app::RenderOptions o = app::scene_from_log(first, k, with_trace(k, opts));
      o.subtitle = "seed " + std::to_string(first.seed) + ", t = " + std::to_string(first.frames[k].time_s).substr(0, 5) + " s";
      char name[32];
      std::snprintf(name, sizeof name, "frame_%05d.png", n++);
      app::render_scenario(*sc, o, std::filesystem::path(r.frames_dir) / name);
    }
  }
  std::map<std::string, int> counts;
  double goal_time = 0.0;
  long traffic_collisions = 0;
  for (const auto& e : results) {
    ++counts[sim::to_string(e.outcome)];
    if (e.outcome == sim::EpisodeEvent::kReachedGoal) goal_time += e.time_s;
    traffic_collisions += e.traffic_collisions;
  }
  const int reached = counts["reached_goal"];
  if (r.json) {
    nlohmann::json j;
    j["scenario"] = sc->name;
    j["driver"] = driver.label();
    nlohmann::json eps = nlohmann::json::array();
    for (const auto& e : results)
      eps.push_back({{"seed", e.seed}, {"outcome", sim::to_string(e.outcome)}, {"steps", e.steps}, {"time_s", e.time_s},
                     {"traffic_collisions", e.traffic_collisions}, {"vehicles", e.vehicles},
                     {"log_hash", e.log_hash}, {"reason", e.reason}});
    j["episodes"] = eps;
    j["summary"] = {{"episodes", results.size()}, {"outcomes", counts},
                    {"success_rate", static_cast<double>(reached) / results.size()},
                    {"mean_time_to_goal_s", reached ? goal_time / reached : 0.0},
                    {"traffic_collisions", traffic_collisions}};
    if (!r.render_out.empty()) j["picture"] = r.render_out;
    print(j);
    return 0;
  }
  std::printf("%s: %zu episode%s, %s (seeds %llu..%llu)\n", sc->name.c_str(), results.size(),
              results.size() == 1 ? "" : "s", driver.label().c_str(), static_cast<unsigned long long>(r.seed),
              static_cast<unsigned long long>(r.seed + results.size() - 1));
  if (results.size() <= 20) {
    for (const auto& e : results)
      std::printf("  seed %-6llu %-13s %6.1f s  %3ld cars  %s\n", static_cast<unsigned long long>(e.seed),
                  sim::to_string(e.outcome), e.time_s, e.vehicles, e.reason.c_str());
  }
  std::printf("summary: success %d/%zu (%.1f%%)", reached, results.size(), 100.0 * reached / results.size());
  for (const auto& [k, n] : counts)
    if (k != "reached_goal") std::printf(", %s %d", k.c_str(), n);
  if (reached) std::printf(", mean time to goal %.1f s", goal_time / reached);
  std::printf(", traffic-vs-traffic collisions %ld\n", traffic_collisions);
  if (!r.render_out.empty()) std::printf("wrote %s\n", r.render_out.c_str());
  return 0;
}

int cmd_follow(const std::string& leader_csv, const std::string& idm_spec, const std::string& scheme,
               double leader_length, const std::string& start, bool json) {
  const auto leader = app::read_leader_csv(leader_csv);
  const sim::IdmDriver idm = app::parse_idm_spec(idm_spec);
  std::optional<std::pair<double, double>> fs;
  if (!start.empty()) {
    const auto comma = start.find(',');
    if (comma == std::string::npos) throw std::runtime_error("--follower-start: expected POSITION,SPEED");
    try {
      fs = {std::stod(start.substr(0, comma)), std::stod(start.substr(comma + 1))};
    } catch (const std::exception&) {
      throw std::runtime_error("--follower-start: expected POSITION,SPEED as numbers, got \"" + start + "\"");
    }
    if (fs->second < 0) throw std::runtime_error("--follower-start: the speed must be >= 0");
  }
  const auto rows = app::follow_leader(leader, idm, scheme == "euler" ? sim::UpdateScheme::kEuler : sim::UpdateScheme::kBallistic,
                                       leader_length, fs);
  if (json) {
    nlohmann::json j;
    j["scheme"] = scheme;
    j["idm"] = {{"v0", idm.v0_mps}, {"a", idm.a_max_mps2}, {"b", idm.b_mps2}, {"T", idm.T_s},
                {"s0", idm.s0_m}, {"delta", idm.delta}, {"bmax", idm.emergency_mps2}};
    j["leader_length_m"] = leader_length;
    nlohmann::json arr = nlohmann::json::array();
    for (const auto& r : rows)
      arr.push_back({{"t", r.t_s}, {"position", r.position_m}, {"speed", r.speed_mps}, {"gap", r.gap_m},
                     {"acceleration", r.accel_mps2}});
    j["follower"] = arr;
    print(j);
    return 0;
  }
  std::printf("t,position,speed,gap,acceleration\n");
  for (const auto& r : rows)
    std::printf("%.10g,%.17g,%.17g,%.17g,%.17g\n", r.t_s, r.position_m, r.speed_mps, r.gap_m, r.accel_mps2);
  return 0;
}

int write_bench(const app::BenchResult& result, const std::string& out_dir, bool json) {
  if (!out_dir.empty()) {
    std::filesystem::create_directories(out_dir);
    std::ofstream(std::filesystem::path(out_dir) / "bench.md") << app::table_markdown(result);
    std::ofstream(std::filesystem::path(out_dir) / "episodes.csv") << app::episodes_csv(result);
    std::ofstream(std::filesystem::path(out_dir) / "bench.json") << app::to_json(result).dump(2) << "\n";
  }
  if (json) {
    print(app::to_json(result));
    return 0;
  }
  std::printf("%s", app::table_markdown(result).c_str());
  std::map<std::string, int> failures;
  for (const auto& e : result.episodes)
    if (e.outcome != "reached_goal") ++failures[e.scenario + ": " + e.outcome];
  if (!failures.empty()) {
    std::printf("\nfailures:");
    for (const auto& [k, n] : failures) std::printf(" %s x%d;", k.c_str(), n);
    std::printf("\n");
  }
  if (!out_dir.empty()) std::printf("wrote %s/bench.md, episodes.csv, bench.json\n", out_dir.c_str());
  return 0;
}

int cmd_bench(app::BenchConfig cfg, const std::string& seeds, const std::string& shard, const std::string& out_dir,
              bool json) {
  if (cfg.scenario_files.empty())
    for (const char* f : {"scenarios/intersection.yaml", "scenarios/merge.yaml", "scenarios/overtake.yaml"})
      cfg.scenario_files.push_back(f);
  cfg.seeds = app::parse_seed_list(seeds);
  std::tie(cfg.shard_index, cfg.shard_count) = app::parse_shard(shard);
  if (cfg.workers <= 0) cfg.workers = default_workers();
  for (const auto& m : cfg.methods) (void)app::make_predictor(m);  // an unknown method fails now
  const bool tty = isatty(2);
  const auto result = app::run_bench(cfg, [&](std::size_t done, std::size_t total) {
    if (tty) std::fprintf(stderr, "\r[bench] %zu/%zu episodes", done, total);
  });
  if (tty) std::fprintf(stderr, "\n");
  return write_bench(result, out_dir, json);
}

int cmd_bench_merge(const std::vector<std::string>& files, const std::string& out_dir, bool json) {
  std::vector<app::BenchResult> parts;
  for (const std::string& f : files) {
    std::ifstream in(f);
    if (!in) throw std::runtime_error(f + ": cannot open the bench result");
    nlohmann::json j;
    try {
      in >> j;
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error(f + ": not valid JSON: " + e.what());
    }
    parts.push_back(app::bench_from_json(j, f));
  }
  return write_bench(app::merge_bench(parts), out_dir, json);
}

int cmd_perf_plan(const std::string& file, int cycles, bool json) {
  auto sc = std::make_shared<const sim::Scenario>(sim::load_scenario(file));
  // Observations from a real episode (the rule-based ego drives), one planning cycle on each.
  sim::Episode ep(sc);
  ep.reset(1);
  std::vector<sim::Observation> obs;
  std::vector<sim::EgoState> egos;
  while (!ep.done() && static_cast<int>(obs.size()) < 60) {
    ep.step(sim::rule_based_plan(ep.world()));
    obs.push_back(sim::observe(ep.log(), ep.log().frames.size() - 1, *sc));
    egos.push_back(ep.world().ego_state());
  }
  auto predictor = app::make_predictor("cvtr");
  planner::PlannerParams params;
  sim::Rng rng(1);
  using Clock = std::chrono::steady_clock;
  std::vector<double> gen_us, pred_us, cost_us, total_us;
  int candidates = 0;
  for (int c = 0; c < cycles; ++c) {
    const std::size_t k = static_cast<std::size_t>(c) % obs.size();
    const auto t0 = Clock::now();
    const auto cands = planner::generate_candidates(obs[k], egos[k], sc->graph, params.sampling);
    const auto t1 = Clock::now();
    const auto pred = predictor->predict(obs[k], planner::to_plan_batch(cands, obs[k].frame));
    const auto t2 = Clock::now();
    const auto goals = planner::path_goals(obs[k], sc->graph, sc->ego.goal_lane);
    double sink = 0.0;
    for (int i = 0; i < static_cast<int>(cands.size()); ++i)
      sink += planner::evaluate(cands[static_cast<std::size_t>(i)], i, pred, obs[k].frame,
                                goals[static_cast<std::size_t>(cands[static_cast<std::size_t>(i)].path)], params.cost).total;
    const auto t3 = Clock::now();
    (void)sink;
    candidates = static_cast<int>(cands.size());
    gen_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    pred_us.push_back(std::chrono::duration<double, std::micro>(t2 - t1).count());
    cost_us.push_back(std::chrono::duration<double, std::micro>(t3 - t2).count());
    total_us.push_back(std::chrono::duration<double, std::micro>(t3 - t0).count());
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  auto p95 = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, v.size() * 95 / 100)];
  };
  if (json) {
    print({{"benchmark", "plan"}, {"scenario", sc->name}, {"predictor", "cvtr"}, {"cycles", cycles},
           {"candidates", candidates}, {"median_us", {{"generate", median(gen_us)}, {"predict", median(pred_us)},
           {"cost", median(cost_us)}, {"total", median(total_us)}}}, {"p95_total_us", p95(total_us)}});
  } else {
    std::printf("planning cycle on %s with CVTR, %d candidates, %d cycles, 1 thread\n", sc->name.c_str(), candidates, cycles);
    std::printf("  median: candidates %.1f us, prediction %.1f us, cost %.1f us, total %.1f us (p95 %.1f us)\n",
                median(gen_us), median(pred_us), median(cost_us), median(total_us), p95(total_us));
  }
  return 0;
}

int cmd_check_parity(const std::string& weights, const std::vector<std::string>& cases, bool json) {
  bool all_ok = true;
  nlohmann::json arr = nlohmann::json::array();
  for (const std::string& c : cases) {
    const predictor::ParityReport r = predictor::check_parity(weights, c);
    all_ok &= r.ok();
    nlohmann::json jt = nlohmann::json::array();
    if (!json) std::printf("%s (batch %d): %s\n", c.c_str(), r.batch, r.ok() ? "OK" : "FAILED");
    for (const auto& t : r.tensors) {
      jt.push_back({{"tensor", t.name}, {"max_abs_error", t.max_abs_error}, {"tolerance", t.tolerance}, {"ok", t.ok()}});
      if (!json)
        std::printf("  %-28s max |error| %.3g %s\n", t.name.c_str(), t.max_abs_error, t.ok() ? "" : "  ABOVE TOLERANCE");
    }
    arr.push_back({{"case", c}, {"batch", r.batch}, {"ok", r.ok()}, {"tensors", jt}});
  }
  if (json) print({{"weights", weights}, {"ok", all_ok}, {"cases", arr}});
  return all_ok ? 0 : 3;
}

int cmd_perf_predictor(const std::string& model, int threads, int candidates, int repeats, bool json) {
  const predictor::PredictorPerf p = predictor::benchmark_predictor(model, threads, candidates, repeats, 7);
  if (json) {
    print({{"benchmark", "predictor"}, {"threads", p.threads}, {"candidates", p.candidates}, {"agents", p.agents},
           {"planning_cycle_ms", p.planning_cycle_ms}, {"planning_cycle_gflops", p.planning_cycle_gflops},
           {"reference_pattern_ms", p.reference_pattern_ms}, {"batched_forward_ms", p.batched_forward_ms},
           {"kernels", predictor::kernel_isa()}});
    return 0;
  }
  std::printf("neural predictor, paper-size model, %d thread%s, K = %d candidates x %d agents (median)\n", p.threads,
              p.threads == 1 ? "" : "s", p.candidates, p.agents);
  std::printf("  planning cycle (encode once, one batched folded decode): %7.2f ms  (%.1f GFLOP/s)\n", p.planning_cycle_ms,
              p.planning_cycle_gflops);
  std::printf("  reference pattern (%d separate B = 1 forwards):          %7.2f ms\n", p.candidates, p.reference_pattern_ms);
  std::printf("  one full forward with B = %d:                            %7.2f ms\n", p.candidates, p.batched_forward_ms);
  std::printf("  kernels: %s (training steps: interplay perf train)\n", predictor::kernel_isa().c_str());
  return 0;
}

int cmd_perf_train(const std::vector<std::string>& scenarios, int threads, int batch, int steps, int reference_steps, bool json) {
  const learn::TrainPerf p = learn::benchmark_training(scenarios, threads, batch, steps, reference_steps, 7);
  const learn::StepTiming& t = p.parts;
  const std::vector<std::pair<const char*, double>> parts{
      {"encoder_forward", t.encoder_forward}, {"decoder_forward", t.decoder_forward}, {"loss", t.loss},
      {"decoder_backward", t.decoder_backward}, {"encoder_backward", t.encoder_backward}, {"optimizer", t.optimizer}};
  const double sum = t.total();
  if (json) {
    nlohmann::json jp;
    for (const auto& [k, v] : parts) jp[k] = {{"ms", v}, {"share", sum > 0 ? v / sum : 0.0}};
    print({{"benchmark", "train"}, {"threads", p.threads}, {"batch", p.batch}, {"steps", p.steps}, {"kernels", p.kernels},
           {"step_ms", p.step_ms}, {"step_min_ms", p.step_min_ms}, {"gflops", p.gflops}, {"sample_ms", p.sample_ms},
           {"parts", jp}, {"reference_step_ms", p.reference_step_ms}, {"reference_steps", p.reference_steps},
           {"speedup", p.reference_step_ms > 0 ? p.reference_step_ms / p.step_ms : 0.0}});
    return 0;
  }
  std::printf("gradient step, paper-size model, B = %d, %d thread%s, %s kernels (median of %d steps)\n", p.batch, p.threads,
              p.threads == 1 ? "" : "s", p.kernels.c_str(), p.steps);
  std::printf("  step (forward, loss, backward, clip, Adam): %7.1f ms  (min %.1f; %.0f GFLOP/s of the reference's work)\n",
              p.step_ms, p.step_min_ms, p.gflops);
  for (const auto& [k, v] : parts) std::printf("    %-18s %7.1f ms  %5.1f %%\n", k, v, sum > 0 ? 100.0 * v / sum : 0.0);
  std::printf("  batch from the replay buffer:               %7.1f ms\n", p.sample_ms);
  if (p.reference_steps > 0)
    std::printf("  reference modules + torch::optim::Adam:     %7.1f ms  (%.1fx slower)\n", p.reference_step_ms,
                p.reference_step_ms / p.step_ms);
  return 0;
}

// Ctrl-C during training: the loop polls this between episodes, saves and returns. A signal handler
// can only reach a global; it is the app's, not a library's.
std::atomic<bool> g_stop_training{false};
extern "C" void on_sigint(int) { g_stop_training.store(true); }

int cmd_train(const learn::TrainConfig& cfg, const std::string& out, const std::string& resume, bool json) {
  std::signal(SIGINT, on_sigint);
  const bool tty = isatty(2);
  const auto start = std::chrono::steady_clock::now();
  nlohmann::json reports = nlohmann::json::array();
  double pace = 0.0;
  const int total_episodes = cfg.episodes > 0 ? cfg.episodes : 1000;
  const auto report = [&](const learn::EpisodeReport& r) {
    // ETA from the recent pace (episodes before training starts are much faster than later ones).
    pace = pace == 0.0 ? r.seconds : 0.9 * pace + 0.1 * r.seconds;
    const double eta = pace * (total_episodes - r.episode);
    if (json) {
      reports.push_back({{"episode", r.episode}, {"scenario", r.scenario}, {"outcome", r.outcome}, {"epsilon", r.epsilon},
                         {"success_rate", r.success_rate}, {"gradient_steps", r.gradient_steps}, {"loss", r.loss},
                         {"ade", r.ade}, {"fde", r.fde}, {"seconds", r.seconds}});
    } else if (tty || r.episode % 10 == 0 || r.episode == cfg.episodes) {
      std::fprintf(stderr, "%s[train] episode %d/%d %-12s %-12s eps %.2f success(60) %.2f steps %ld loss %.4f ADE %.2f FDE %.2f  %.1f s/ep, ETA %.0f min%s",
                   tty ? "\r" : "", r.episode, total_episodes, r.scenario.c_str(), r.outcome.c_str(), r.epsilon, r.success_rate,
                   r.gradient_steps, r.loss, r.ade, r.fde, r.seconds, eta / 60.0, tty ? "" : "\n");
    }
  };
  if (resume.empty()) learn::run_training(cfg, out, report, &g_stop_training);
  else learn::resume_training(resume, cfg.episodes, cfg.threads, report, &g_stop_training);
  if (isatty(2)) std::fprintf(stderr, "\n");
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (json) {
    print({{"run_dir", resume.empty() ? out : resume}, {"episodes", reports}, {"wall_s", wall}, {"interrupted", g_stop_training.load()}});
  } else {
    std::printf("%s after %.1f s: %s/model.ipred, predictor_log.csv, planner_log.csv, config.yaml, checkpoint/\n",
                g_stop_training.load() ? "interrupted, checkpoint saved" : "trained", wall, (resume.empty() ? out : resume).c_str());
  }
  return 0;
}

int cmd_perf_sim(const std::vector<int>& sizes, long steps, bool collisions, bool json) {
  nlohmann::json arr = nlohmann::json::array();
  if (!json)
    std::printf("traffic: 3-lane straight road, IDM + MOBIL, 0.1 s steps, %ld steps, 1 thread, collision checks %s\n",
                steps, collisions ? "on" : "off");
  for (int n : sizes) {
    const app::SimPerf p = app::benchmark_sim(n, steps, collisions, 2024);
    if (json) {
      arr.push_back(app::to_json(p));
    } else {
      std::printf("  N = %5d on %5.0f m: %9.0f steps/s  %6.2f M vehicle-updates/s  (%.0f ns each)  lane changes %ld, collisions %ld\n",
                  p.vehicles, p.road_length_m, p.steps_per_s, p.vehicle_updates_per_s / 1e6, p.ns_per_vehicle_update,
                  p.lane_changes, p.traffic_collisions);
    }
  }
  if (json) print({{"benchmark", "sim"}, {"results", arr}});
  return 0;
}

int cmd_perf_frenet(const std::string& file, long queries, bool json) {
  const sim::Scenario sc = sim::load_scenario(file);
  const app::FrenetPerf p = app::benchmark_frenet(sc, queries, 12345);
  if (json) {
    nlohmann::json j = app::to_json(p);
    j["scenario"] = sc.name;
    j["lanes"] = sc.graph.lanes().size();
    print(j);
  } else {
    std::printf("frenet projection on %s (%zu lanes), %ld queries, 1 thread\n", sc.name.c_str(),
                sc.graph.lanes().size(), p.queries);
    std::printf("  points on lanes:      %10.0f queries/s (%.3f us each)\n", p.on_lane_per_s, 1e6 / p.on_lane_per_s);
    std::printf("  points anywhere:      %10.0f queries/s (%.3f us each)\n", p.anywhere_per_s, 1e6 / p.anywhere_per_s);
    std::printf("  round-trip max error: %.3g m, misses %.3g%%\n", p.max_roundtrip_error_m, 100 * p.miss_fraction);
  }
  return 0;
}

void add_render_flags(CLI::App* c, app::RenderOptions& o) {
  c->add_flag("--conflicts", o.conflict_zones, "shade junction conflict zones");
  c->add_flag("--lane-names", o.lane_names, "label lanes");
  c->add_option("--scale", o.pixels_per_m, "pixels per metre (default: fit ~1400 px)")->check(CLI::Range(0.5, 100.0));
}

}  // namespace

int main(int argc, char** argv) {
  // Keep freed memory mapped: LibTorch allocates and frees tensors of a few MB every step, and
  // glibc's default returns them to the kernel, paying a page fault per page on each reuse
  // (measured as a fifth of the predictor's time).
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  CLI::App cli{"interplay: interaction-aware prediction and planning for autonomous driving"};
  cli.require_subcommand(1);
  bool json = false;
  std::string file, out;
  app::RenderOptions ropts;

  auto* validate = cli.add_subcommand("validate", "check a scenario file and print a summary");
  validate->add_option("scenario", file, "scenario YAML")->required();
  validate->add_flag("--json", json, "print one JSON document");
  bool params = false;
  validate->add_flag("--params", params, "also print the merged parameters");

  auto* render = cli.add_subcommand("render", "draw a scenario (SVG or PNG by extension)");
  render->add_option("scenario", file, "scenario YAML")->required();
  render->add_option("-o,--output", out, "output picture (.svg or .png)")->required();
  render->add_flag("--json", json, "print one JSON document");
  add_render_flags(render, ropts);

  RunArgs rargs;
  auto* run = cli.add_subcommand("run", "run seeded episodes of a scenario file");
  run->add_option("scenario", rargs.file, "scenario YAML")->required();
  run->add_option("--seed", rargs.seed, "seed of the first episode (episode k uses seed + k)");
  run->add_option("--episodes", rargs.episodes, "number of episodes")->check(CLI::Range(1, 1000000));
  run->add_option("--workers", rargs.workers, "worker threads (default: all cores)")->check(CLI::Range(1, 256));
  run->add_option("--render", rargs.render_out, "picture of the first episode's last step with trails (.svg/.png)");
  run->add_option("--at", rargs.render_at, "draw this step (since the ego appeared) instead of the last")->check(CLI::Range(0L, 100000L));
  run->add_option("--frames", rargs.frames_dir, "write PNG frames of the first episode into this folder");
  run->add_option("--frame-every", rargs.frame_every, "steps between frames")->check(CLI::Range(1, 1000));
  run->add_option("--execution", rargs.execution, "ego execution model")->check(CLI::IsMember({"bicycle", "target-pose"}));
  run->add_option("--scheme", rargs.scheme, "IDM update scheme")->check(CLI::IsMember({"ballistic", "euler"}));
  run->add_option("--driver", rargs.driver, "who drives the ego")->check(CLI::IsMember({"planner", "rule"}));
  run->add_option("--predictor", rargs.predictor, "the planner's predictor (default: neural with the shipped model)")
      ->check(CLI::IsMember({"cvtr", "neural"}));
  run->add_option("--model", rargs.model, "neural: a checkpoint (.ipred) or reference weights (.json); default models/interplay.ipred");
  run->add_option("--device", rargs.device, "neural: cpu (or cuda where LibTorch has it)");
  run->add_option("--replan-every", rargs.replan_every, "steps between plans")->check(CLI::Range(1, 30));
  run->add_flag("--json", rargs.json, "print one JSON document");
  add_render_flags(run, ropts);

  app::BenchConfig bcfg;
  bcfg.methods.clear();
  std::string bench_seeds = "0-49", bench_shard = "0/1", bench_out;
  auto* bench = cli.add_subcommand("bench", "scenarios x methods x seeded flows, the paper's table");
  bench->add_option("scenarios", bcfg.scenario_files, "scenario files (default: the three paper scenarios)");
  std::vector<std::string> bench_methods;
  std::vector<std::string> bench_models;
  bench->add_option("--predictor", bench_methods, "methods: cvtr and/or neural (each --model is one neural method)")
      ->check(CLI::IsMember({"cvtr", "neural"}));
  bench->add_option("--model", bench_models, "checkpoints (.ipred) or reference weights (.json), one method each");
  bench->add_option("--seeds", bench_seeds, "traffic-flow seeds, e.g. 0-49 or 1,5,9");
  bench->add_option("--workers", bcfg.workers, "worker threads (default: all cores)")->check(CLI::Range(1, 256));
  bench->add_option("--shard", bench_shard, "run only shard i of n (i/n); combine with bench-merge");
  bench->add_option("--replan-every", bcfg.replan_every, "steps between plans")->check(CLI::Range(1, 30));
  bench->add_option("-o,--out", bench_out, "folder for bench.md, episodes.csv, bench.json");
  bench->add_flag("--json", json, "print one JSON document");

  std::string parity_weights;
  std::vector<std::string> parity_cases;
  auto* parity = cli.add_subcommand("check-parity", "compare the LibTorch predictor with reference test vectors");
  parity->add_option("--weights", parity_weights, "reference weights.json")->required();
  parity->add_option("cases", parity_cases, "case folders (manifest.json + .bin tensors)")->required();
  parity->add_flag("--json", json, "print one JSON document");

  learn::TrainConfig tcfg;
  std::string train_out = "runs/train";
  bool no_interaction = false, no_exploration = false;
  auto* train = cli.add_subcommand("train", "online learning of the interaction-aware predictor (paper Algorithm 1)");
  train->add_option("scenarios", tcfg.scenario_files, "scenario files (default: the three paper scenarios)");
  train->add_option("-o,--out", train_out, "run folder (model, logs, merged config)");
  train->add_option("--episodes", tcfg.episodes, "episodes")->check(CLI::Range(1, 1000000));
  train->add_option("--steps-per-episode", tcfg.steps_per_episode, "gradient steps after each episode")->check(CLI::Range(0, 100000));
  train->add_option("--min-buffer", tcfg.min_buffer_episodes, "episodes stored before training starts")->check(CLI::Range(1, 1000000));
  train->add_option("--batch", tcfg.batch, "batch size")->check(CLI::Range(1, 4096));
  train->add_option("--seed", tcfg.seed, "run seed");
  train->add_option("--checkpoint-every", tcfg.checkpoint_every, "episodes between checkpoints")->check(CLI::Range(1, 1000000));
  train->add_option("--threads", tcfg.threads, "torch threads for the gradient steps (default: every core; planning uses 1)")
      ->check(CLI::Range(1, 256));
  std::string train_resume, train_config;
  train->add_option("--config", train_config, "training configuration YAML (flags given too override it)");
  train->add_option("--resume", train_resume, "continue the run in this folder from its last checkpoint");
  train->add_flag("--no-interaction", no_interaction, "ablation: the decoder does not see the plan");
  train->add_flag("--no-exploration", no_exploration, "ablation: epsilon = 0");
  train->add_flag("--json", json, "print one JSON document");

  std::vector<std::string> merge_files;
  std::string merge_out;
  auto* bench_merge = cli.add_subcommand("bench-merge", "combine bench shards (bench.json files) exactly");
  bench_merge->add_option("results", merge_files, "bench.json of each shard")->required();
  bench_merge->add_option("-o,--out", merge_out, "folder for the combined bench.md, episodes.csv, bench.json");
  bench_merge->add_flag("--json", json, "print one JSON document");

  std::string leader_csv, idm_spec, follow_scheme = "ballistic", follower_start;
  double leader_length = 5.0;
  auto* follow = cli.add_subcommand("follow", "an IDM follower behind a recorded leader (CSV t,position,speed)");
  follow->add_option("leader", leader_csv, "leader CSV: t, front-bumper position, speed")->required();
  follow->add_option("--idm", idm_spec, "v0=..,a=..,b=..,T=..,s0=..,delta=..[,bmax=..] (defaults 13.89,2.6,4.5,1,2.5,4,9)");
  follow->add_option("--scheme", follow_scheme, "update scheme")->check(CLI::IsMember({"ballistic", "euler"}));
  follow->add_option("--leader-length", leader_length, "leader length (m)")->check(CLI::Range(0.0, 50.0));
  follow->add_option("--follower-start", follower_start, "POSITION,SPEED of the follower's front bumper at t0");
  follow->add_flag("--json", json, "print one JSON document");

  auto* perf = cli.add_subcommand("perf", "speed benchmarks");
  perf->require_subcommand(1);
  long queries = 1000000;
  auto* perf_frenet = perf->add_subcommand("frenet", "Frenet projection speed");
  perf_frenet->add_option("scenario", file, "scenario YAML")->required();
  perf_frenet->add_option("--queries", queries, "number of queries")->check(CLI::Range(1L, 100000000L));
  perf_frenet->add_flag("--json", json, "print one JSON document");
  std::vector<int> sizes{30, 100, 1000};
  long sim_steps = 6000;
  bool no_collisions = false;
  int plan_cycles = 2000;
  auto* perf_plan = perf->add_subcommand("plan", "planning-cycle time with CVTR");
  perf_plan->add_option("scenario", file, "scenario YAML")->required();
  perf_plan->add_option("--cycles", plan_cycles, "planning cycles")->check(CLI::Range(1, 1000000));
  perf_plan->add_flag("--json", json, "print one JSON document");
  std::string perf_model;
  int perf_threads = 1, perf_candidates = 21, perf_repeats = 20;
  auto* perf_pred = perf->add_subcommand("predictor", "neural predictor speed: the planning cycle and the reference's patterns");
  perf_pred->add_option("--model", perf_model, "checkpoint or reference weights.json (default: random weights)");
  perf_pred->add_option("--threads", perf_threads, "torch threads")->check(CLI::Range(1, 64));
  perf_pred->add_option("--candidates", perf_candidates, "candidates per cycle")->check(CLI::Range(1, 200));
  perf_pred->add_option("--repeats", perf_repeats, "timed repeats")->check(CLI::Range(1, 1000));
  perf_pred->add_flag("--json", json, "print one JSON document");
  auto* perf_train = perf->add_subcommand("train", "gradient-step speed: ms per step, GFLOP/s, time per part, the reference's step");
  std::vector<std::string> perf_train_scenarios{"scenarios/intersection.yaml", "scenarios/merge.yaml", "scenarios/overtake.yaml"};
  int perf_train_threads = default_workers(), perf_train_batch = 32, perf_train_steps = 20, perf_train_reference = 5;
  perf_train->add_option("scenarios", perf_train_scenarios, "scenarios whose episodes fill the replay buffer");
  perf_train->add_option("--threads", perf_train_threads, "torch threads (default: every core)")->check(CLI::Range(1, 256));
  perf_train->add_option("--batch", perf_train_batch, "batch size")->check(CLI::Range(1, 4096));
  perf_train->add_option("--steps", perf_train_steps, "timed steps")->check(CLI::Range(1, 100000));
  perf_train->add_option("--reference-steps", perf_train_reference, "timed steps of the reference implementation (0: skip)")
      ->check(CLI::Range(0, 1000));
  perf_train->add_flag("--json", json, "print one JSON document");
  auto* perf_sim = perf->add_subcommand("sim", "traffic simulation speed (vehicle-updates/s)");
  perf_sim->add_option("--vehicles", sizes, "vehicle counts")->check(CLI::Range(1, 100000));
  perf_sim->add_option("--steps", sim_steps, "steps")->check(CLI::Range(1L, 10000000L));
  perf_sim->add_flag("--no-collisions", no_collisions, "skip the collision checks");
  perf_sim->add_flag("--json", json, "print one JSON document");

  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return cli.exit(e);  // --help
    std::cerr << "interplay: error: " << e.what() << " (see interplay --help)\n";
    return 2;
  }
  try {
    if (*validate) return cmd_validate(file, json, params);
    if (*render) return cmd_render(file, out, ropts, json);
    if (*run) return cmd_run(rargs, ropts);
    if (*follow) return cmd_follow(leader_csv, idm_spec, follow_scheme, leader_length, follower_start, json);
    if (*perf_sim) return cmd_perf_sim(sizes, sim_steps, !no_collisions, json);
    if (*perf_plan) return cmd_perf_plan(file, plan_cycles, json);
    if (*perf_pred) return cmd_perf_predictor(perf_model, perf_threads, perf_candidates, perf_repeats, json);
    if (*perf_train) return cmd_perf_train(perf_train_scenarios, perf_train_threads, perf_train_batch, perf_train_steps,
                                           perf_train_reference, json);
    if (*bench) {
      // Methods in the order given: cvtr, then one neural method per model.
      std::vector<std::string> methods;
      if (bench_methods.empty() && bench_models.empty()) {
        // The paper's comparison: CVTR and the shipped model.
        bench_methods = {"cvtr", "neural"};
        bench_models = {default_model()};
      }
      for (const auto& m : bench_methods)
        if (m == "cvtr" && std::find(methods.begin(), methods.end(), "cvtr") == methods.end()) methods.push_back("cvtr");
      const bool neural = std::find(bench_methods.begin(), bench_methods.end(), "neural") != bench_methods.end();
      if (neural && bench_models.empty()) bench_models = {default_model()};
      for (const auto& f : bench_models) methods.push_back("neural:" + f);
      bcfg.methods = methods;
      return cmd_bench(bcfg, bench_seeds, bench_shard, bench_out, json);
    }
    if (*bench_merge) return cmd_bench_merge(merge_files, merge_out, json);
    if (*parity) return cmd_check_parity(parity_weights, parity_cases, json);
    if (*train) {
      if (!train_config.empty()) {
        // The file first, then the flags that were given on the command line.
        learn::TrainConfig flags = tcfg;
        tcfg = learn::load_train_config(train_config);
        if (train->count("scenarios")) tcfg.scenario_files = flags.scenario_files;
        if (train->count("--episodes")) tcfg.episodes = flags.episodes;
        if (train->count("--steps-per-episode")) tcfg.steps_per_episode = flags.steps_per_episode;
        if (train->count("--min-buffer")) tcfg.min_buffer_episodes = flags.min_buffer_episodes;
        if (train->count("--batch")) tcfg.batch = flags.batch;
        if (train->count("--seed")) tcfg.seed = flags.seed;
        if (train->count("--checkpoint-every")) tcfg.checkpoint_every = flags.checkpoint_every;
        if (train->count("--threads")) tcfg.threads = flags.threads;
      }
      if (no_interaction) tcfg.use_interaction = false;
      if (no_exploration) tcfg.exploration = false;
      if (!train_resume.empty() && train->count("--episodes") == 0) tcfg.episodes = 0;  // keep the run's own count
      if (!train_resume.empty() && train->count("--threads") == 0) tcfg.threads = 0;    // and its thread count
      return cmd_train(tcfg, train_out, train_resume, json);
    }
    if (*perf_frenet) return cmd_perf_frenet(file, queries, json);
  } catch (const sim::ConfigError& e) {
    std::cerr << "interplay: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "interplay: error: " << e.what() << "\n";
    return 1;
  }
  return 1;
}
