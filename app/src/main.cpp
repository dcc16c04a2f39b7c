// interplay: one binary for the users' habits. main() only wires the subcommands (one file each
// under commands/) to the parser and turns errors into one line and an exit code.

#include <malloc.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <map>
#include <thread>

#include "commands/commands.hpp"
#include "interplay/predictor/kernel_set.hpp"
#include "interplay/sim/config_error.hpp"
#include "core/paths.hpp"
#include "core/version.hpp"

namespace interplay::app {

int default_workers() { return static_cast<int>(std::max(1u, std::thread::hardware_concurrency())); }

std::vector<std::string> paper_scenarios() {
  std::vector<std::string> out;
  for (const char* f : {"scenarios/intersection.yaml", "scenarios/merge.yaml", "scenarios/overtake.yaml"})
    out.push_back(data_file(f).string());
  return out;
}

namespace {

// The commands in groups, for `interplay` alone and for --help (each command's one-line purpose
// is its own description).
const std::vector<std::pair<std::string, std::vector<std::string>>>& command_groups() {
  static const std::vector<std::pair<std::string, std::vector<std::string>>> groups{
      {"Run and look", {"run", "render", "validate"}},
      {"Benchmark and experiments", {"bench", "bench-merge", "evaluate", "experiment"}},
      {"Train", {"train", "train-rl"}},
      {"Traffic and SUMO", {"calibrate", "export-sumo", "import-sumo", "follow"}},
      {"Checks and tools", {"check-parity", "config", "perf"}}};
  return groups;
}

const char* const kFirstSteps =
    "First steps:\n"
    "  interplay run scenarios/intersection.yaml --render out.png   one episode with the shipped model, and a picture\n"
    "  interplay bench --seeds 0-9                                  the paper's table on ten flows per scenario\n"
    "Each command has --help; every command that prints results takes --json.";

// CLI11 2.1 has no non-throwing lookup.
CLI::App* find_command(CLI::App& cli, const std::string& name) {
  for (CLI::App* sub : cli.get_subcommands({}))
    if (sub->get_name() == name) return sub;
  return nullptr;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

void print_overview(CLI::App& cli) {
  std::printf("interplay: interaction-aware prediction and planning for autonomous driving\n\nUsage: interplay COMMAND [OPTIONS]\n");
  for (const auto& [group, names] : command_groups()) {
    std::printf("\n%s:\n", group.c_str());
    for (const std::string& n : names) {
      const CLI::App* sub = find_command(cli, n);
      if (sub) std::printf("  %-14s %s\n", n.c_str(), sub->get_description().c_str());
    }
  }
  std::printf("\n%s\n", kFirstSteps);
}

}  // namespace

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
  app::Log log;
  log.set_command_line(argc, argv);
  cli.add_flag("--json", out.json, "print one JSON document on stdout");
  bool quiet = false, verbose = false;
  std::string log_level;
  cli.add_flag("-q,--quiet", quiet, "diagnostics on stderr: warnings and errors only");
  cli.add_flag("-v,--verbose", verbose, "diagnostics on stderr: also debug lines");
  cli.add_option("--log-level", log_level, "diagnostics on stderr: trace, debug, info (default), warn, error or off (a run folder's interplay.log always has debug)");
  cli.set_version_flag("--version", app::version_text());
  app::Commands commands{out, log, {}};
  for (auto add : {app::add_validate, app::add_render, app::add_run, app::add_bench, app::add_bench_merge, app::add_train, app::add_train_rl, app::add_experiment,
                   app::add_follow, app::add_check_parity, app::add_perf, app::add_config, app::add_export_sumo, app::add_import_sumo, app::add_calibrate, app::add_evaluate})
    add(cli, commands);
  for (const auto& [group, names] : app::command_groups())
    for (const std::string& n : names)
      if (CLI::App* sub = app::find_command(cli, n)) sub->group(group);
  cli.footer(std::string(app::kFirstSteps) + "\n");
  if (argc == 1) {  // `interplay` alone introduces itself
    app::print_overview(cli);
    return 0;
  }
  // An unknown command, named, with the nearest ones (CLI11 would say only that an argument was
  // not expected).
  if (argv[1][0] != '-' && !app::find_command(cli, argv[1])) {
    const std::string word = argv[1];
    std::vector<std::pair<std::size_t, std::string>> near;
    for (const CLI::App* sub : cli.get_subcommands({})) near.emplace_back(app::edit_distance(word, sub->get_name()), sub->get_name());
    std::sort(near.begin(), near.end());
    std::string hint;
    for (std::size_t k = 0; k < near.size() && k < 3; ++k) hint += (hint.empty() ? "" : ", ") + near[k].second;
    log.error("unknown command '" + word + "'; the nearest: " + hint + " (interplay alone lists them all)");
    return 2;
  }
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return cli.exit(e);  // --help
    log.error(std::string(e.what()) + " (see interplay --help)");
    return 2;
  }
  try {
    log.set_level(!log_level.empty() ? app::parse_log_level(log_level) : quiet ? app::LogLevel::kWarn : verbose ? app::LogLevel::kDebug : app::LogLevel::kInfo);
  } catch (const std::exception& e) {
    log.error(e.what());
    return 2;
  }
  try {
    (void)predictor::default_kernel_set();  // a bad INTERPLAY_KERNELS is an error for every command
  } catch (const std::invalid_argument& e) {
    log.error(e.what());
    return 2;
  }
  try {
    for (const app::Command& c : commands.list)
      if (c.app->parsed()) return c.run();
  } catch (const sim::ConfigError& e) {
    log.error(e.what());
    return 2;
  } catch (const std::exception& e) {
    log.error(e.what());
    return 1;
  }
  return 1;
}
