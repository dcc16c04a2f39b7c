#pragma once
// The subcommands of `interplay`, one file each: its options, its callback, its result.

#include <CLI/CLI.hpp>
#include <functional>
#include <vector>

#include "core/log.hpp"
#include "core/output.hpp"

namespace interplay::app {

/// A parsed subcommand runs its callback; the callback's return value is the exit code.
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

/// Everything main() wires together: the commands, the shared printer (results) and the log
/// (diagnostics).
struct Commands {
  Output& out;
  Log& log;
  std::vector<Command> list;
  void add(CLI::App* app, std::function<int()> run) { list.push_back({app, std::move(run)}); }
};

void add_validate(CLI::App& cli, Commands& c);
void add_render(CLI::App& cli, Commands& c);
void add_run(CLI::App& cli, Commands& c);
void add_bench(CLI::App& cli, Commands& c);
void add_bench_merge(CLI::App& cli, Commands& c);
void add_train(CLI::App& cli, Commands& c);
void add_train_rl(CLI::App& cli, Commands& c);
void add_experiment(CLI::App& cli, Commands& c);
void add_follow(CLI::App& cli, Commands& c);
void add_check_parity(CLI::App& cli, Commands& c);
void add_perf(CLI::App& cli, Commands& c);
void add_config(CLI::App& cli, Commands& c);
void add_export_sumo(CLI::App& cli, Commands& c);
void add_import_sumo(CLI::App& cli, Commands& c);
void add_calibrate(CLI::App& cli, Commands& c);
void add_evaluate(CLI::App& cli, Commands& c);

struct RenderOptions;
/// --conflicts, --lane-names, --scale for the commands that draw.
void add_render_flags(CLI::App* cmd, RenderOptions& options);

/// Workers for episode-parallel commands: every core.
int default_workers();
/// The three paper scenarios, found through data_file().
std::vector<std::string> paper_scenarios();

}  // namespace interplay::app
