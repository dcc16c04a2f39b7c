// `interplay perf ...`: speed benchmarks. They print figures; tests never assert on wall time.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <stdexcept>

#include "commands.hpp"
#include "interplay/predictor/kernel_set.hpp"
#include "core/episodes.hpp"
#include "interplay/planner/candidates.hpp"
#include "interplay/planner/closed_loop.hpp"
#include "interplay/planner/cost.hpp"
#include "interplay/planner/planner.hpp"
#include "interplay/predictor/cvtr.hpp"
#include "interplay/predictor/oracle.hpp"
#include "interplay/sim/counterfactual.hpp"
#include "core/neural_plugin.hpp"
#include "interplay/sim/config.hpp"
#include "interplay/sim/ego_driver.hpp"
#include "interplay/sim/observation.hpp"
#include "interplay/sim/scenario.hpp"
#include "core/paths.hpp"
#include "eval/perf.hpp"
#include "eval/bench.hpp"
#include "traffic/sumo_world.hpp"
#include "interplay/learn/rl_train.hpp"

namespace interplay::app {

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double p95(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, v.size() * 95 / 100)];
}

void add_perf_frenet(CLI::App* perf, Commands& c) {
  struct Opts {
    std::string file;
    long queries = 1000000;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = perf->add_subcommand("frenet", "Frenet projection speed");
  shipped_data(cmd->add_option("scenario", o->file, "scenario YAML")->required());
  cmd->add_option("--queries", o->queries, "number of queries")->check(CLI::Range(1L, 100000000L));
  c.add(cmd, [o, &out = c.out] {
    const sim::Scenario sc = sim::load_scenario(o->file);
    const FrenetPerf p = benchmark_frenet(sc, o->queries, 12345);
    nlohmann::json j = to_json(p);
    j["scenario"] = sc.name;
    j["lanes"] = sc.graph.lanes().size();
    out.emit(j, [&] {
      std::printf("frenet projection on %s (%zu lanes), %ld queries, 1 thread\n", sc.name.c_str(), sc.graph.lanes().size(), p.queries);
      std::printf("  points on lanes:      %10.0f queries/s (%.3f us each)\n", p.on_lane_per_s, 1e6 / p.on_lane_per_s);
      std::printf("  points anywhere:      %10.0f queries/s (%.3f us each)\n", p.anywhere_per_s, 1e6 / p.anywhere_per_s);
      std::printf("  round-trip max error: %.3g m, misses %.3g%%\n", p.max_roundtrip_error_m, 100 * p.miss_fraction);
    });
    return 0;
  });
}

void add_perf_plan(CLI::App* perf, Commands& c) {
  struct Opts {
    std::string file;
    int cycles = 2000;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = perf->add_subcommand("plan", "planning-cycle time with CVTR");
  shipped_data(cmd->add_option("scenario", o->file, "scenario YAML")->required());
  cmd->add_option("--cycles", o->cycles, "planning cycles")->check(CLI::Range(1, 1000000));
  c.add(cmd, [o, &out = c.out] {
    auto sc = std::make_shared<const sim::Scenario>(sim::load_scenario(o->file));
    // Observations from a real episode (the rule-based ego drives), one planning cycle on each.
    const planner::PlannerParams params;
    sim::Episode ep(sc);
    ep.reset(1);
    std::vector<sim::Observation> obs;
    std::vector<sim::EgoState> egos;
    while (!ep.done() && static_cast<int>(obs.size()) < 60) {
      ep.step(sim::rule_based_plan(ep.world()));
      obs.push_back(sim::observe(ep.log(), ep.log().frames.size() - 1, *sc, 120.0, params.path_lanes == planner::PathLanes::kRoad));
      egos.push_back(ep.world().ego_state());
    }
    if (obs.empty()) throw std::runtime_error(o->file + ": the episode ended before the ego planned once: nothing to time");
    auto predictor = make_predictor("cvtr");
    using Clock = std::chrono::steady_clock;
    std::vector<double> gen_us, pred_us, cost_us, total_us;
    int candidates = 0;
    for (int k = 0; k < o->cycles; ++k) {
      const std::size_t i = static_cast<std::size_t>(k) % obs.size();
      const auto t0 = Clock::now();
      const auto cands = planner::generate_candidates(obs[i], egos[i], sc->graph, params.sampling);
      const auto t1 = Clock::now();
      const auto pred = predictor->predict(obs[i], planner::to_plan_batch(cands, obs[i].frame));
      const auto t2 = Clock::now();
      const auto goals = planner::path_goals(obs[i], sc->graph, sc->ego.goal_lane, sc->ego.goal, params.cost.route_length_m);
      double sink = 0.0;
      for (int q = 0; q < static_cast<int>(cands.size()); ++q)
        sink += planner::evaluate(cands[static_cast<std::size_t>(q)], q, pred, obs[i].frame,
                                  obs[i].reference_paths[static_cast<std::size_t>(cands[static_cast<std::size_t>(q)].path)],
                                  goals[static_cast<std::size_t>(cands[static_cast<std::size_t>(q)].path)], params.cost).total;
      const auto t3 = Clock::now();
      (void)sink;
      candidates = static_cast<int>(cands.size());
      gen_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      pred_us.push_back(std::chrono::duration<double, std::micro>(t2 - t1).count());
      cost_us.push_back(std::chrono::duration<double, std::micro>(t3 - t2).count());
      total_us.push_back(std::chrono::duration<double, std::micro>(t3 - t0).count());
    }
    out.emit({{"benchmark", "plan"}, {"scenario", sc->name}, {"predictor", "cvtr"}, {"cycles", o->cycles}, {"candidates", candidates},
              {"median_us", {{"generate", median(gen_us)}, {"predict", median(pred_us)}, {"cost", median(cost_us)}, {"total", median(total_us)}}},
              {"p95_total_us", p95(total_us)}},
             [&] {
               std::printf("planning cycle on %s with CVTR, %d candidates, %d cycles, 1 thread\n", sc->name.c_str(), candidates, o->cycles);
               std::printf("  median: candidates %.1f us, prediction %.1f us, cost %.1f us, total %.1f us (p95 %.1f us)\n",
                           median(gen_us), median(pred_us), median(cost_us), median(total_us), p95(total_us));
             });
    return 0;
  });
}

// --kernels: the sets to time, each in turn in this run ("active": the one in use; "all": every
// set this CPU runs, fastest first).
void add_kernels_option(CLI::App* cmd, std::string& kernels) {
  cmd->add_option("--kernels", kernels,
                  "kernel sets to time in this run: active (the one in use), all (every set this CPU runs), or a name "
                  "(avx512, avx2, scalar); every set computes the same bits")
      ->check(CLI::IsMember({"active", "all", "avx512", "avx2", "scalar"}))
      ->default_str("active");
}

std::vector<std::string> kernel_sets_of(const std::string& kernels) {
  if (kernels == "active") return {predictor::kernel_set_name(predictor::default_kernel_set())};
  if (kernels == "all") {
    std::vector<std::string> out;
    for (predictor::KernelSet s : predictor::supported_kernel_sets()) out.push_back(predictor::kernel_set_name(s));
    return out;
  }
  return {predictor::kernel_set_name(predictor::parse_kernel_set(kernels, "--kernels"))};
}

// Runs `one(set)` for every requested set and emits one JSON object (or, for several sets, one
// per set under "runs"), each with the machine it ran on; the text of each run follows the other.
void per_kernel_set(Output& out, const std::string& benchmark, const std::string& kernels, int threads,
                    const std::function<std::pair<nlohmann::json, std::function<void()>>(const std::string&)>& one) {
  std::vector<nlohmann::json> runs;
  std::vector<std::function<void()>> texts;
  const std::string cpu = predictor::cpu_model();
  for (const std::string& set : kernel_sets_of(kernels)) {
    std::pair<nlohmann::json, std::function<void()>> r;
    neural().with_kernels(set, [&] { r = one(set); });
    r.first["kernels"] = set;
    r.first["cpu"] = cpu;
    runs.push_back(r.first);
    texts.push_back(r.second);
  }
  nlohmann::json j = runs.size() == 1 ? runs.front() : nlohmann::json{{"benchmark", benchmark}, {"runs", runs}};
  out.emit(j, [&] {
    for (std::size_t i = 0; i < texts.size(); ++i) {
      if (i > 0) std::printf("\n");
      std::printf("machine: %s, %s kernels, %d thread%s\n", cpu.c_str(), runs[i]["kernels"].get<std::string>().c_str(), threads,
                  threads == 1 ? "" : "s");
      texts[i]();
    }
  });
}

void add_perf_predictor(CLI::App* perf, Commands& c) {
  struct Opts {
    std::string model, kernels = "active";
    int threads = 1, candidates = 21, repeats = 20;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = perf->add_subcommand("predictor", "neural predictor speed: the planning cycle and the reference's patterns");
  cmd->add_option("--model", o->model, "checkpoint or reference weights.json (default: random weights)");
  cmd->add_option("--threads", o->threads, "torch threads")->check(CLI::Range(1, 64));
  cmd->add_option("--candidates", o->candidates, "candidates per cycle")->check(CLI::Range(1, 200));
  cmd->add_option("--repeats", o->repeats, "timed repeats")->check(CLI::Range(1, 1000));
  add_kernels_option(cmd, o->kernels);
  c.add(cmd, [o, &out = c.out] {
    per_kernel_set(out, "predictor", o->kernels, o->threads, [&](const std::string&) {
      const predictor::PredictorPerf p = neural().benchmark_predictor(o->model, o->threads, o->candidates, o->repeats, 7);
      nlohmann::json j{{"benchmark", "predictor"}, {"threads", p.threads}, {"candidates", p.candidates}, {"agents", p.agents},
                       {"planning_cycle_ms", p.planning_cycle_ms}, {"planning_cycle_gflops", p.planning_cycle_gflops},
                       {"reference_pattern_ms", p.reference_pattern_ms}, {"batched_forward_ms", p.batched_forward_ms}};
      std::function<void()> text = [p] {
        std::printf("neural predictor, paper-size model, %d thread%s, K = %d candidates x %d agents (median)\n", p.threads,
                    p.threads == 1 ? "" : "s", p.candidates, p.agents);
        std::printf("  planning cycle (encode once, one batched folded decode): %7.2f ms  (%.1f GFLOP/s)\n", p.planning_cycle_ms,
                    p.planning_cycle_gflops);
        std::printf("  reference pattern (%d separate B = 1 forwards):          %7.2f ms\n", p.candidates, p.reference_pattern_ms);
        std::printf("  one full forward with B = %d:                            %7.2f ms\n", p.candidates, p.batched_forward_ms);
      };
      return std::make_pair(j, text);
    });
    return 0;
  });
}

void add_perf_train(CLI::App* perf, Commands& c) {
  struct Opts {
    std::vector<std::string> scenarios;
    std::string kernels = "active";
    int threads = default_workers(), batch = 32, steps = 20, reference = 5;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = perf->add_subcommand("train", "gradient-step speed: ms per step, GFLOP/s, time per part, the reference's step");
  shipped_data(cmd->add_option("scenarios", o->scenarios, "scenarios whose episodes fill the replay buffer (default: the paper's three)"));
  cmd->add_option("--threads", o->threads, "torch threads (default: every core)")->check(CLI::Range(1, 256));
  cmd->add_option("--batch", o->batch, "batch size")->check(CLI::Range(1, 4096));
  cmd->add_option("--steps", o->steps, "timed steps")->check(CLI::Range(1, 100000));
  cmd->add_option("--reference-steps", o->reference, "timed steps of the reference implementation (0: skip)")->check(CLI::Range(0, 1000));
  add_kernels_option(cmd, o->kernels);
  c.add(cmd, [o, &out = c.out] {
    const auto scenarios = o->scenarios.empty() ? paper_scenarios() : o->scenarios;
    per_kernel_set(out, "train", o->kernels, o->threads, [&](const std::string&) {
      const learn::TrainPerf p = neural().benchmark_training(scenarios, o->threads, o->batch, o->steps, o->reference, 7);
      const learn::StepTiming& t = p.parts;
      const std::vector<std::pair<const char*, double>> parts{
          {"encoder_forward", t.encoder_forward}, {"decoder_forward", t.decoder_forward}, {"loss", t.loss},
          {"decoder_backward", t.decoder_backward}, {"encoder_backward", t.encoder_backward}, {"optimizer", t.optimizer}};
      const double sum = t.total();
      nlohmann::json jp;
      for (const auto& [k, v] : parts) jp[k] = {{"ms", v}, {"share", sum > 0 ? v / sum : 0.0}};
      nlohmann::json j{{"benchmark", "train"}, {"threads", p.threads}, {"batch", p.batch}, {"steps", p.steps},
                       {"step_ms", p.step_ms}, {"step_min_ms", p.step_min_ms}, {"gflops", p.gflops}, {"sample_ms", p.sample_ms},
                       {"parts", jp}, {"reference_step_ms", p.reference_step_ms}, {"reference_steps", p.reference_steps},
                       {"speedup", p.reference_step_ms > 0 ? p.reference_step_ms / p.step_ms : 0.0}};
      std::function<void()> text = [p, parts, sum] {
        std::printf("gradient step, paper-size model, B = %d, %d thread%s (median of %d steps)\n", p.batch, p.threads,
                    p.threads == 1 ? "" : "s", p.steps);
        std::printf("  step (forward, loss, backward, clip, Adam): %7.1f ms  (min %.1f; %.0f GFLOP/s of the reference's work)\n",
                    p.step_ms, p.step_min_ms, p.gflops);
        for (const auto& [k, v] : parts) std::printf("    %-18s %7.1f ms  %5.1f %%\n", k, v, sum > 0 ? 100.0 * v / sum : 0.0);
        std::printf("  batch from the replay buffer:               %7.1f ms\n", p.sample_ms);
        if (p.reference_steps > 0)
          std::printf("  reference modules + torch::optim::Adam:     %7.1f ms  (%.1fx slower)\n", p.reference_step_ms,
                      p.reference_step_ms / p.step_ms);
      };
      return std::make_pair(j, text);
    });
    return 0;
  });
}

void add_perf_sim(CLI::App* perf, Commands& c) {
  struct Opts {
    std::vector<int> sizes{30, 100, 1000};
    long steps = 6000;
    bool no_collisions = false;
    std::vector<std::string> sets;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = perf->add_subcommand("sim", "traffic simulation speed (vehicle-updates/s)");
  cmd->add_option("--set", o->sets,
                  "traffic.driver.KEY=VALUE (repeatable): a driver value of the benchmark's traffic, e.g. the traffic before the "
                  "calibration (docs/traffic.md); the cars' IDM values are the benchmark's own");
  cmd->add_option("--vehicles", o->sizes, "vehicle counts")->check(CLI::Range(1, 100000));
  cmd->add_option("--steps", o->steps, "steps")->check(CLI::Range(1L, 10000000L));
  cmd->add_flag("--no-collisions", o->no_collisions, "skip the collision checks");
  c.add(cmd, [o, &out = c.out] {
    sim::DriverParams driver;
    const std::string prefix = "traffic.driver.";
    for (const std::string& a : o->sets) {
      if (a.rfind(prefix, 0) != 0) throw sim::ConfigError({"--set", 0, a.substr(0, a.find('='))}, "perf sim takes traffic.driver.KEY=VALUE only");
      sim::apply_assignment(sim::describe(driver), a.substr(prefix.size()), "--set " + a);
    }
    std::vector<SimPerf> results;
    for (int n : o->sizes) results.push_back(benchmark_sim(n, o->steps, !o->no_collisions, 2024, driver));
    nlohmann::json arr = nlohmann::json::array();
    for (const auto& p : results) arr.push_back(to_json(p));
    out.emit({{"benchmark", "sim"}, {"results", arr}, {"set", o->sets}}, [&] {
      std::printf("traffic: 3-lane straight road, IDM + MOBIL, 0.1 s steps, %ld steps, 1 thread, collision checks %s\n", o->steps,
                  o->no_collisions ? "off" : "on");
      for (const std::string& a : o->sets) std::printf("traffic: --set %s\n", a.c_str());
      for (const auto& p : results)
        std::printf("  N = %5d on %5.0f m: %9.0f steps/s  %6.2f M vehicle-updates/s  (%.0f ns each)  lane changes %ld, collisions %ld\n",
                    p.vehicles, p.road_length_m, p.steps_per_s, p.vehicle_updates_per_s / 1e6, p.ns_per_vehicle_update,
                    p.lane_changes, p.traffic_collisions);
    });
    return 0;
  });
}

void add_perf_world(CLI::App* perf, Commands& c) {
  struct Opts {
    std::vector<std::string> files;
    std::string seeds = "0-9";
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = perf->add_subcommand("world", "an episode's wall time in the interplay world and in the SUMO world, and the SUMO world's share in TraCI");
  shipped_data(cmd->add_option("scenarios", o->files, "scenario files (default: the three paper scenarios)"));
  cmd->add_option("--seeds", o->seeds, "episodes' seeds (the planner with CVTR drives, 1 worker)");
  c.add(cmd, [o, &out = c.out] {
    const std::vector<std::string> files = o->files.empty() ? paper_scenarios() : o->files;
    const std::vector<std::uint64_t> seeds = parse_seed_list(o->seeds);
    DriverSpec d;
    d.predictor = "cvtr";
    nlohmann::json rows = nlohmann::json::array();
    for (const std::string& f : files) {
      auto sc = std::make_shared<const sim::Scenario>(sim::load_scenario(f));
      const auto t0 = std::chrono::steady_clock::now();
      const auto own = run_episodes(sc, seeds, 1, sim::EpisodeParams{}, d);
      const double own_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const auto t1 = std::chrono::steady_clock::now();
      auto sumo = std::make_shared<const SumoWorld>(sc);
      const double build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
      const auto t2 = std::chrono::steady_clock::now();
      const auto theirs = run_episodes(sc, seeds, 1, sim::EpisodeParams{}, d, nullptr, 0, nullptr, {}, SumoWorld::factory(sumo));
      const double sumo_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t2).count();
      long own_steps = 0, sumo_steps = 0;
      for (const auto& e : own) own_steps += e.steps;
      for (const auto& e : theirs) sumo_steps += e.steps;
      const double n = static_cast<double>(seeds.size());
      rows.push_back({{"scenario", sc->name}, {"episodes", seeds.size()}, {"interplay_episode_ms", 1e3 * own_s / n},
                      {"sumo_episode_ms", 1e3 * sumo_s / n}, {"sumo_network_build_ms", 1e3 * build_s},
                      {"sumo_traci_share", sumo->traci_seconds() / sumo_s}, {"sumo_traci_steps", sumo->traci_steps()},
                      {"interplay_ego_steps", own_steps}, {"sumo_ego_steps", sumo_steps}});
    }
    out.emit({{"benchmark", "world"}, {"cpu", predictor::cpu_model()}, {"results", rows}}, [&] {
      std::printf("machine: %s, 1 worker; the planner with CVTR; %zu episodes per scenario and world\n", predictor::cpu_model().c_str(),
                  seeds.size());
      for (const auto& r : rows)
        std::printf("  %-13s interplay world %7.1f ms/episode   SUMO world %7.1f ms/episode (%.0f%% of it in TraCI, SUMO's step "
                    "included; %ld SUMO steps; network built once in %.0f ms)\n",
                    r["scenario"].get<std::string>().c_str(), r["interplay_episode_ms"].get<double>(), r["sumo_episode_ms"].get<double>(),
                    100.0 * r["sumo_traci_share"].get<double>(), r["sumo_traci_steps"].get<long>(), r["sumo_network_build_ms"].get<double>());
    });
    return 0;
  });
}

void add_perf_fork(CLI::App* perf, Commands& c) {
  struct Opts {
    std::vector<std::string> files;
    std::string seeds = "0-9";
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = perf->add_subcommand("fork", "the cost of a fork of the world, of a candidate's 3 s rollout, and of the oracle's planning cycle against CVTR's");
  shipped_data(cmd->add_option("scenarios", o->files, "scenario files (default: the three paper scenarios)"));
  cmd->add_option("--seeds", o->seeds, "episodes' seeds (the planner with CVTR drives; every planning cycle is timed)");
  c.add(cmd, [o, &out = c.out] {
    const std::vector<std::string> files = o->files.empty() ? paper_scenarios() : o->files;
    const std::vector<std::uint64_t> seeds = parse_seed_list(o->seeds);
    using Clock = std::chrono::steady_clock;
    const auto us = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::micro>(b - a).count(); };
    nlohmann::json rows = nlohmann::json::array();
    for (const std::string& f : files) {
      auto sc = std::make_shared<const sim::Scenario>(sim::load_scenario(f));
      std::vector<double> fork_us, rollout_us, oracle_us, cvtr_us;
      std::vector<double> cars, candidates;
      const planner::ClosedLoopParams cl;
      predictor::CvtrPredictor cvtr;
      predictor::OraclePredictor oracle;
      for (const std::uint64_t seed : seeds) {
        sim::Episode ep(sc);
        ep.reset(seed);
        sim::Rng rng(1);
        planner::drive_episode(ep, cvtr, cl, rng, [&](const planner::PlanResult& r, const sim::Observation& obs) {
          if (r.candidates.empty()) return;
          cars.push_back(static_cast<double>(ep.world().vehicle_count()));
          candidates.push_back(static_cast<double>(r.candidates.size()));
          auto t0 = Clock::now();
          std::size_t sink = 0;
          {
            const sim::World copy = ep.world().fork();
            sink += copy.vehicle_count();
          }  // the copy's release counts too
          auto t1 = Clock::now();
          fork_us.push_back(us(t0, t1));
          if (sink != ep.world().vehicle_count()) throw std::logic_error("a fork lost cars");
          t0 = Clock::now();
          (void)sim::roll_out(ep.world(), r.candidates.front().trajectory, ep.params().execution, sc->simulation.step_s, {});
          t1 = Clock::now();
          rollout_us.push_back(us(t0, t1));
          sim::Rng prng(2);
          t0 = Clock::now();
          (void)planner::plan(obs, ep.world().ego_state(), *sc, cvtr, cl.planner, prng);
          t1 = Clock::now();
          oracle.see_episode(ep);
          (void)planner::plan(obs, ep.world().ego_state(), *sc, oracle, cl.planner, prng);
          const auto t2 = Clock::now();
          cvtr_us.push_back(us(t0, t1));
          oracle_us.push_back(us(t1, t2));
        });
      }
      if (fork_us.empty()) throw std::runtime_error(f + ": no planning cycle to time");
      rows.push_back({{"scenario", sc->name}, {"cycles", fork_us.size()}, {"median_cars", median(cars)}, {"median_candidates", median(candidates)},
                      {"fork_us", median(fork_us)}, {"rollout_3s_us", median(rollout_us)}, {"oracle_cycle_us", median(oracle_us)},
                      {"oracle_cycle_p95_us", p95(oracle_us)}, {"cvtr_cycle_us", median(cvtr_us)}});
    }
    out.emit({{"benchmark", "fork"}, {"cpu", predictor::cpu_model()}, {"results", rows}}, [&] {
      std::printf("machine: %s, 1 thread; every planning cycle of %zu episodes per scenario (the planner with CVTR drives); medians\n",
                  predictor::cpu_model().c_str(), seeds.size());
      for (const auto& r : rows)
        std::printf("  %-13s %5zu cycles, %2.0f cars, %2.0f candidates: fork %6.1f us, a candidate's 3 s rollout %7.1f us, "
                    "oracle cycle %8.1f us (p95 %8.1f), CVTR cycle %6.1f us\n",
                    r["scenario"].get<std::string>().c_str(), r["cycles"].get<std::size_t>(), r["median_cars"].get<double>(),
                    r["median_candidates"].get<double>(), r["fork_us"].get<double>(), r["rollout_3s_us"].get<double>(),
                    r["oracle_cycle_us"].get<double>(), r["oracle_cycle_p95_us"].get<double>(), r["cvtr_cycle_us"].get<double>());
    });
    return 0;
  });
}

}  // namespace

void add_perf_rl(CLI::App* perf, Commands& c) {
  struct Opts {
    int decisions = 300, updates = 20;
    std::string kernels = "active";
    ConfigOptions config;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = perf->add_subcommand("rl", "RL baselines: environment step, policy decision and update times, estimated training time");
  cmd->add_option("--decisions", o->decisions, "decisions collected with random actions")->check(CLI::Range(10, 1000000));
  cmd->add_option("--updates", o->updates, "updates timed")->check(CLI::Range(1, 100000));
  o->config.add_to(cmd);
  o->config.alias(cmd, "--algo", "algo", "ppo, sac or td3");
  o->config.alias(cmd, "--threads", "threads", "torch intra-op threads");
  add_kernels_option(cmd, o->kernels);
  c.add(cmd, [o, &out = c.out] {
    learn::RlTrainConfig cfg;
    cfg.scenario_files = paper_scenarios();
    o->config.apply(sim::describe(cfg));
    per_kernel_set(out, "rl", o->kernels, cfg.threads, [&](const std::string&) {
      const learn::RlPerf p = neural().benchmark_rl(cfg, o->decisions, o->updates);
      nlohmann::json j{{"benchmark", "rl"},
                       {"algo", p.algo},
                       {"threads", p.threads},
                       {"d_model", p.d_model},
                       {"env_step_ms", p.env_step_ms},
                       {"act_ms", p.act_ms},
                       {"update_ms", p.update_ms},
                       {"updates_per_decision", p.updates_per_decision},
                       {"sim_steps_per_decision", p.sim_steps_per_decision},
                       {"budget_steps", p.budget_steps},
                       {"estimated_training_min", p.estimated_training_min}};
      std::function<void()> text = [p] {
        std::printf("%s, d_model %d, %d torch thread(s)\n", p.algo.c_str(), p.d_model, p.threads);
        std::printf("  environment decision: %8.3f ms (%.2f simulator steps)\n", p.env_step_ms, p.sim_steps_per_decision);
        std::printf("  policy decision:      %8.3f ms (deterministic, batch 1)\n", p.act_ms);
        std::printf("  update:               %8.3f ms (%.4g per decision)\n", p.update_ms, p.updates_per_decision);
        std::printf("  estimated training:   %8.1f min for %ld simulator steps\n", p.estimated_training_min, p.budget_steps);
      };
      return std::make_pair(j, text);
    });
    return 0;
  });
}

void add_perf(CLI::App& cli, Commands& c) {
  auto* perf = cli.add_subcommand("perf", "speed benchmarks");
  perf->require_subcommand(1);
  add_perf_frenet(perf, c);
  add_perf_plan(perf, c);
  add_perf_predictor(perf, c);
  add_perf_train(perf, c);
  add_perf_sim(perf, c);
  add_perf_rl(perf, c);
  add_perf_world(perf, c);
  add_perf_fork(perf, c);
}

}  // namespace interplay::app
