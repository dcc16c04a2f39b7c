// interplay: one binary for the users' habits. main() only wires the subcommands (one file each
// under commands/) to the parser and turns errors into one line and an exit code.

#include <malloc.h>

#include <CLI/CLI.hpp>
#include <iostream>
#include <thread>

#include "commands/commands.hpp"
#include "interplay/predictor/kernel_set.hpp"
#include "interplay/sim/config_error.hpp"
#include "paths.hpp"
#include "version.hpp"

namespace interplay::app {

int default_workers() { return static_cast<int>(std::max(1u, std::thread::hardware_concurrency())); }

std::vector<std::string> paper_scenarios() {
  std::vector<std::string> out;
  for (const char* f : {"scenarios/intersection.yaml", "scenarios/merge.yaml", "scenarios/overtake.yaml"})
    out.push_back(data_file(f).string());
  return out;
}

}  // namespace interplay::app

int main(int argc, char** argv) {
  using namespace interplay;
  // Keep freed memory mapped: LibTorch allocates and frees tensors of a few MB every step, and
  // glibc's default returns them to the kernel, paying a page fault per page on each reuse.
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  CLI::App cli{"interplay: interaction-aware prediction and planning for autonomous driving"};
  cli.require_subcommand(1);
  cli.fallthrough();  // --json is the top level's and applies to every subcommand
  app::Output out;
  cli.add_flag("--json", out.json, "print one JSON document on stdout");
  cli.set_version_flag("--version", app::version_text());
  app::Commands commands{out, {}};
  for (auto add : {app::add_validate, app::add_render, app::add_run, app::add_bench, app::add_bench_merge, app::add_train, app::add_train_rl, app::add_experiment,
                   app::add_follow, app::add_check_parity, app::add_perf, app::add_config, app::add_export_sumo, app::add_calibrate, app::add_evaluate})
    add(cli, commands);
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return cli.exit(e);  // --help
    std::cerr << "interplay: error: " << e.what() << " (see interplay --help)\n";
    return 2;
  }
  try {
    (void)predictor::default_kernel_set();  // a bad INTERPLAY_KERNELS is an error for every command
  } catch (const std::invalid_argument& e) {
    std::cerr << "interplay: error: " << e.what() << "\n";
    return 2;
  }
  try {
    for (const app::Command& c : commands.list)
      if (c.app->parsed()) return c.run();
  } catch (const sim::ConfigError& e) {
    std::cerr << "interplay: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "interplay: error: " << e.what() << "\n";
    return 1;
  }
  return 1;
}
