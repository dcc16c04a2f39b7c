// `interplay config`: every configuration key with its default, range, unit and meaning.

#include <cstdio>
#include <cstdlib>

#include "commands.hpp"
#include "interplay/learn/online.hpp"
#include "interplay/learn/rl_train.hpp"
#include "interplay/predictor/kernel_set.hpp"
#include "eval/experiment.hpp"
#include "core/paths.hpp"
#include "core/settings.hpp"

namespace interplay::app {

void add_config(CLI::App& cli, Commands& c) {
  struct Opts {
    std::string which = "all";
    bool dump = false, markdown = false, paths = false, kernels = false;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = cli.add_subcommand("config", "the configuration keys of run/bench, train and train-rl, with their defaults and docs");
  cmd->add_option("which", o->which, "run (run and bench), train, train-rl, experiment, or all")
      ->check(CLI::IsMember({"run", "train", "train-rl", "experiment", "all"}));
  cmd->add_flag("--dump", o->dump, "print the defaults as YAML with their docs (the default action)");
  cmd->add_flag("--markdown", o->markdown, "print the reference tables (docs/configuration.md)");
  cmd->add_flag("--paths", o->paths, "print where shipped data (models, scenarios, configs) is looked for");
  cmd->add_flag("--kernels", o->kernels, "print the neural kernel sets this CPU runs and the one in use (INTERPLAY_KERNELS)");
  c.add(cmd, [o, &out = c.out] {
    RunSettings run;
    learn::TrainConfig train;
    train.scenario_files = {"scenarios/intersection.yaml", "scenarios/merge.yaml", "scenarios/overtake.yaml"};
    learn::RlTrainConfig rl;
    rl.scenario_files = train.scenario_files;
    ExperimentConfig experiment;
    const sim::Schema run_schema = sim::describe(run), train_schema = sim::describe(train), rl_schema = sim::describe(rl),
                      experiment_schema = sim::describe(experiment);
    const bool want_run = o->which == "run" || o->which == "all", want_train = o->which == "train" || o->which == "all",
               want_rl = o->which == "train-rl" || o->which == "all", want_experiment = o->which == "experiment" || o->which == "all";
    nlohmann::json j;
    if (want_run) j["run"] = nlohmann::json::parse(sim::to_json_text(run_schema));
    if (want_train) j["train"] = nlohmann::json::parse(sim::to_json_text(train_schema));
    if (want_rl) j["train-rl"] = nlohmann::json::parse(sim::to_json_text(rl_schema));
    if (want_experiment) j["experiment"] = nlohmann::json::parse(sim::to_json_text(experiment_schema));
    j["data_folders"] = data_folder_description();
    nlohmann::json sets = nlohmann::json::array();
    for (predictor::KernelSet k : predictor::supported_kernel_sets()) sets.push_back(predictor::kernel_set_name(k));
    const std::string active = predictor::kernel_set_name(predictor::default_kernel_set());
    j["kernels"] = {{"active", active}, {"supported", sets}, {"cpu", predictor::cpu_model()}};
    out.emit(j, [&] {
      if (o->kernels) {
        std::printf("kernel sets this CPU runs (fastest first): %s\nin use: %s (%s)\nCPU: %s\nEvery set computes the same bits.\n",
                    [&] {
                      std::string t;
                      for (const auto& s : sets) t += (t.empty() ? "" : ", ") + s.get<std::string>();
                      return t;
                    }().c_str(),
                    active.c_str(), std::getenv("INTERPLAY_KERNELS") ? "INTERPLAY_KERNELS" : "the fastest; INTERPLAY_KERNELS=avx512|avx2|scalar chooses",
                    predictor::cpu_model().c_str());
        return;
      }
      if (o->paths) {
        std::printf("shipped data is looked for in the working directory, then: %s\n", data_folder_description().c_str());
        return;
      }
      if (o->markdown) {
        if (want_run) std::printf("## run and bench (`--config FILE`, `--set KEY=VALUE`)\n\n%s\n", sim::markdown_table(run_schema).c_str());
        if (want_train) std::printf("## train (`--config FILE`, `--set KEY=VALUE`)\n\n%s", sim::markdown_table(train_schema).c_str());
        if (want_rl) std::printf("%s## train-rl (`--config FILE`, `--set KEY=VALUE`)\n\n%s", want_train ? "\n" : "", sim::markdown_table(rl_schema).c_str());
        if (want_experiment)
          std::printf("%s## experiment (`interplay experiment FILE`, `--set KEY=VALUE`)\n\n%s", want_rl ? "\n" : "",
                      sim::markdown_table(experiment_schema).c_str());
        return;
      }
      if (want_run) std::printf("# run and bench: interplay run|bench --config FILE --set KEY=VALUE\n%s", sim::dump_yaml(run_schema, true).c_str());
      if (want_run && want_train) std::printf("\n");
      if (want_train) std::printf("# train: interplay train --config FILE --set KEY=VALUE\n%s", sim::dump_yaml(train_schema, true).c_str());
      if ((want_run || want_train) && want_rl) std::printf("\n");
      if (want_rl) std::printf("# train-rl: interplay train-rl --config FILE --set KEY=VALUE\n%s", sim::dump_yaml(rl_schema, true).c_str());
      if ((want_run || want_train || want_rl) && want_experiment) std::printf("\n");
      if (want_experiment)
        std::printf("# experiment: interplay experiment FILE --set KEY=VALUE\n%s", sim::dump_yaml(experiment_schema, true).c_str());
    });
    return 0;
  });
}

}  // namespace interplay::app
