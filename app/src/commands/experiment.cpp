// `interplay experiment`: the paper's Tables 1 and 2 and Figure 5 from one configuration, on the
// local cores or as Slurm job arrays.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <optional>

#include "interplay/sim/files.hpp"
#include "commands.hpp"
#include "core/folder_lock.hpp"
#include "eval/experiment.hpp"
#include "core/process.hpp"
#include "eval/training_runs.hpp"
#include "eval/ship.hpp"
#include "core/stop.hpp"

namespace interplay::app {

void add_experiment(CLI::App& cli, Commands& c) {
  struct Opts {
    std::string config_file, out_dir = "runs/experiment", emit_slurm, ship, export_results;
    int jobs = 1;
    bool slurm = false, report_only = false, dry_run = false, status = false;
    ConfigOptions config;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = cli.add_subcommand("experiment", "the paper's experiments (Tables 1-2, Figure 5) from one configuration, locally or on Slurm");
  cmd->add_option("experiment", o->config_file, "experiment configuration (configs/paper.yaml; interplay config experiment lists the keys)")->required();
  cmd->add_option("-o,--out", o->out_dir, "experiment folder (train/, bench/, logs/, tables, figures)");
  cmd->add_option("--jobs", o->jobs, "jobs run at once on this machine (each bench job uses every core)")->check(CLI::Range(1, 256));
  cmd->add_option("--emit-slurm", o->emit_slurm, "write Slurm job-array scripts into this folder, run nothing");
  cmd->add_flag("--slurm", o->slurm, "write the Slurm scripts into OUT/slurm and submit them with sbatch");
  cmd->add_flag("--report-only", o->report_only, "only write the tables and figures from the jobs finished so far (the tables name what is not benched yet)");
  cmd->add_flag("--dry-run", o->dry_run, "print the planned jobs, run nothing");
  cmd->add_option("--ship", o->ship, "copy each trained method's shipped seed (the rule of models/README.md), its logs and generated cards (cards.md, cards.json) into this folder, run nothing; every training must be done");
  cmd->add_option("--export-results", o->export_results, "copy the run's results without weights (bench outputs, training and job logs, done markers) into this folder, run nothing: --report-only there writes the same tables");
  cmd->add_flag("--status", o->status, "print how far each job and training run has got (episodes, curves, wall time), run nothing");
  o->config.add_to(cmd);
  c.add(cmd, [o, &out = c.out, &log = c.log] {
    ExperimentConfig cfg;
    const sim::Schema schema = sim::describe(cfg);
    sim::load_yaml_file(schema, o->config_file);
    o->config.apply(schema);
    const std::filesystem::path dir = o->out_dir;
    const ExperimentPlan plan = plan_experiment(cfg, dir);
    const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe");
    nlohmann::json jobs = nlohmann::json::array();
    for (const auto& j : plan.jobs) jobs.push_back({{"id", j.id}, {"stage", j.stage}, {"args", j.args}, {"done", job_done(j)}});
    if (o->dry_run) {
      out.emit({{"jobs", jobs}}, [&] {
        for (const auto& j : plan.jobs) {
          std::printf("%s %-40s interplay", job_done(j) ? "done" : "todo", j.id.c_str());
          for (const auto& a : j.args) std::printf(" %s", a.c_str());
          std::printf("\n");
        }
      });
      return 0;
    }
    if (o->status) {
      const auto training = summarise_training(plan, dir);
      const TrainingLeft left = training_left(training);
      nlohmann::json left_json{{"seconds_of_one_core", left.seconds}, {"runs", left.runs}, {"methods_without_a_pace", left.no_pace}};
      out.emit({{"jobs", jobs}, {"training", training_json(training)}, {"training_left", left_json}}, [&] {
        for (const char* stage : {"train", "bench", "merge"}) {
          std::size_t n = 0, done = 0;
          for (const auto& j : plan.jobs)
            if (j.stage == stage) {
              ++n;
              done += job_done(j);
            }
          if (n > 0) std::printf("%s jobs: %zu of %zu done\n", stage, done, n);
        }
        if (left.runs > 0 || !left.no_pace.empty()) {
          std::printf("training left: %.1f h of one core for %d runs (%.1f h with two side by side), at the pace of each method's "
                      "finished runs; benches not counted",
                      left.seconds / 3600.0, left.runs, left.seconds / 7200.0);
          if (!left.no_pace.empty()) {
            std::printf("; not counted, no run finished yet:");
            for (std::size_t k = 0; k < left.no_pace.size(); ++k) std::printf("%s %s", k ? "," : "", left.no_pace[k].c_str());
          }
          std::printf("\n");
        }
        if (!training.empty()) std::printf("\n%s", training_markdown(training).c_str());
      });
      return 0;
    }
    if (!o->ship.empty() || !o->export_results.empty()) {
      nlohmann::json result;
      if (!o->export_results.empty()) {
        if (std::filesystem::exists(o->export_results) && !std::filesystem::is_empty(o->export_results))
          throw std::runtime_error("--export-results: " + o->export_results + " is not empty (the export would mix with what is there)");
        result["exported_files"] = export_results(plan, dir, o->export_results);
        result["export"] = o->export_results;
      }
      if (!o->ship.empty()) {
        nlohmann::json written = nlohmann::json::array();
        for (const auto& f : ship_models(plan, o->config_file, dir, o->ship)) written.push_back(f.string());
        result["shipped_files"] = written;
      }
      out.emit(result, [&] {
        if (result.contains("export"))
          std::printf("exported %zu files of %s into %s (no weights)\n", result["exported_files"].get<std::size_t>(), dir.string().c_str(),
                      o->export_results.c_str());
        if (result.contains("shipped_files")) {
          for (const auto& f : result["shipped_files"]) std::printf("shipped %s\n", f.get<std::string>().c_str());
          std::printf("the cards: %s\n", (std::filesystem::path(o->ship) / "cards.md").string().c_str());
        }
      });
      return 0;
    }
    if (!o->emit_slurm.empty() || o->slurm) {
      const std::filesystem::path sdir = o->slurm ? dir / "slurm" : std::filesystem::path(o->emit_slurm);
      const auto files = write_slurm(plan, self, std::filesystem::absolute(o->config_file), std::filesystem::absolute(dir), sdir);
      int rc = 0;
      if (o->slurm) {
        if (find_on_path("sbatch").empty()) throw std::runtime_error("--slurm: sbatch is not on PATH (use --emit-slurm DIR to only write the scripts)");
        rc = run_program({"/bin/bash", (sdir / "submit.sh").string()}, sdir / "submit.log");
        if (rc != 0) throw std::runtime_error("--slurm: submitting failed: see " + (sdir / "submit.log").string());
      }
      out.emit({{"slurm_dir", sdir.string()}, {"submitted", o->slurm}}, [&] {
        std::printf("%s %zu Slurm scripts in %s%s\n", o->slurm ? "submitted" : "wrote", files.size(), sdir.string().c_str(),
                    o->slurm ? " (see submit.log)" : ": run submit.sh there");
      });
      return 0;
    }
    const auto start = std::chrono::steady_clock::now();
    // One experiment per folder: a second would start the same jobs (their own locks would refuse
    // the trainings, but benches and merges would run twice).
    std::optional<FolderLock> lock;
    if (!o->report_only) {
      lock.emplace(dir, "an interplay experiment");
      std::size_t todo = 0;
      for (const auto& j : plan.jobs) todo += !job_done(j);
      log.open_folder(dir, std::to_string(o->jobs) + " jobs at a time", todo < plan.jobs.size() ? "continuing: " + std::to_string(plan.jobs.size() - todo) + " of " +
                                                         std::to_string(plan.jobs.size()) + " jobs already done"
                                                   : "");
      for (const auto& j : plan.jobs)
        log.debug(std::string(job_done(j) ? "done " : "todo ") + j.id + ": interplay " + [&] {
          std::string a;
          for (const auto& x : j.args) a += (a.empty() ? "" : " ") + x;
          return a;
        }());
      double work = 0.0;
      std::size_t finished = 0;
      // Ctrl-C or SIGTERM: no job starts, the running ones are told to stop (training checkpoints).
      const std::atomic<bool>* stop = stop_on_signals();
      const bool finished_all = run_jobs(
          plan, self, dir, o->jobs,
          [&](std::size_t done, std::size_t total, const ExperimentJob& j, double seconds) {
            ++finished;
            work += seconds;
            const double eta = finished ? work / static_cast<double>(finished) * static_cast<double>(todo - finished) / o->jobs : 0.0;
            char line[512];
            std::snprintf(line, sizeof line, "[experiment] %zu/%zu %s (%.0f s), ETA %.0f min", done, total, j.id.c_str(), seconds, eta / 60.0);
            if (out.json) log.debug(line);
            else log.info(line);
          },
          stop);
      if (!finished_all) {
        out.emit({{"interrupted", true}, {"jobs_done", finished}}, [&] {
          std::printf("interrupted: %zu jobs finished this time; the running ones stopped (training with a checkpoint); "
                      "run the same command again to continue\n", finished);
        });
        return stop_exit_status();
      }
    }
    const auto files = write_report(plan, cfg, dir);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    nlohmann::json written = nlohmann::json::array();
    for (const auto& f : files) written.push_back(f.string());
    out.emit({{"jobs", jobs}, {"files", written}, {"wall_s", wall}}, [&] {
      for (const auto& f : files)
        if (f.extension() == ".md") {
          std::printf("## %s\n\n%s\n", f.stem().string().c_str(), sim::read_file(f).c_str());
        }
      if (std::none_of(files.begin(), files.end(), [](const auto& f) { return f.stem() == "table1" || f.stem() == "table2"; }))
        std::printf("no method is benched yet, so no tables: the training figures and training.md only\n");
      std::printf("wrote %zu files in %s after %.1f s\n", files.size(), dir.string().c_str(), wall);
    });
    return 0;
  });
}

}  // namespace interplay::app
