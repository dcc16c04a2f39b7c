// interplay: one binary for the users' habits: validate and render scenario files, run them,
// benchmark. This file only wires command-line options to library calls.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "interplay/sim/config_error.hpp"
#include "interplay/sim/scenario.hpp"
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

int cmd_run(const std::string& file, std::uint64_t seed, int episodes, const std::string& render_out,
            const app::RenderOptions& opts, bool json) {
  const sim::Scenario sc = sim::load_scenario(file);
  // Traffic and episodes arrive with the simulator's behaviour (issue 3); until then `run` checks
  // the scenario, reports its mission and draws its initial scene.
  if (!render_out.empty()) app::render_scenario(sc, opts, render_out);
  if (json) {
    nlohmann::json j = app::summary_json(sc);
    j["seed"] = seed;
    j["episodes_requested"] = episodes;
    j["episodes_run"] = 0;
    j["note"] = "traffic simulation not built yet: scenario checked and rendered only";
    if (!render_out.empty()) j["picture"] = render_out;
    print(j);
  } else {
    std::cout << app::summary_text(sc);
    std::cout << "episodes: none run (traffic simulation not built yet; scenario checked";
    std::cout << (render_out.empty() ? ")\n" : " and drawn)\n");
    if (!render_out.empty()) std::cout << "wrote " << render_out << "\n";
  }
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

  std::uint64_t seed = 0;
  int episodes = 1;
  std::string render_out;
  auto* run = cli.add_subcommand("run", "run a scenario file");
  run->add_option("scenario", file, "scenario YAML")->required();
  run->add_option("--seed", seed, "episode seed");
  run->add_option("--episodes", episodes, "number of episodes")->check(CLI::Range(1, 1000000));
  run->add_option("--render", render_out, "write a picture of the scene (.svg or .png)");
  run->add_flag("--json", json, "print one JSON document");
  add_render_flags(run, ropts);

  auto* perf = cli.add_subcommand("perf", "speed benchmarks");
  perf->require_subcommand(1);
  long queries = 1000000;
  auto* perf_frenet = perf->add_subcommand("frenet", "Frenet projection speed");
  perf_frenet->add_option("scenario", file, "scenario YAML")->required();
  perf_frenet->add_option("--queries", queries, "number of queries")->check(CLI::Range(1L, 100000000L));
  perf_frenet->add_flag("--json", json, "print one JSON document");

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
    if (*run) return cmd_run(file, seed, episodes, render_out, ropts, json);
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
