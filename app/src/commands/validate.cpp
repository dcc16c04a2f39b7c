// `interplay validate` and `interplay render`: a scenario file checked, summarised, drawn.

#include <iostream>

#include "commands.hpp"
#include "interplay/sim/scenario.hpp"
#include "view/render.hpp"
#include "eval/summary.hpp"

namespace interplay::app {

void add_render_flags(CLI::App* cmd, RenderOptions& o) {
  cmd->add_flag("--conflicts", o.conflict_zones, "shade junction conflict zones");
  cmd->add_flag("--lane-names", o.lane_names, "label lanes");
  cmd->add_option("--scale", o.pixels_per_m, "pixels per metre (default: fit ~1400 px)")->check(CLI::Range(0.5, 100.0));
}

void add_validate(CLI::App& cli, Commands& c) {
  struct Opts {
    std::string file;
    bool params = false;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = cli.add_subcommand("validate", "check a scenario file and print a summary");
  shipped_data(cmd->add_option("scenario", o->file, "scenario YAML")->required());
  cmd->add_flag("--params", o->params, "also print the merged parameters");
  c.add(cmd, [o, &out = c.out] {
    const sim::Scenario sc = sim::load_scenario(o->file);
    nlohmann::json j = summary_json(sc);
    if (o->params) j["parameters_yaml"] = sim::dump_parameters(sc);
    out.emit(j, [&] {
      std::cout << summary_text(sc);
      if (o->params) std::cout << "parameters (defaults with this file's overrides):\n" << sim::dump_parameters(sc);
    });
    return 0;
  });
}

void add_render(CLI::App& cli, Commands& c) {
  struct Opts {
    std::string file, out;
    RenderOptions render;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = cli.add_subcommand("render", "draw a scenario (SVG or PNG by extension)");
  shipped_data(cmd->add_option("scenario", o->file, "scenario YAML")->required());
  cmd->add_option("-o,--output", o->out, "output picture (.svg or .png)")->required();
  add_render_flags(cmd, o->render);
  c.add(cmd, [o, &out = c.out] {
    const sim::Scenario sc = sim::load_scenario(o->file);
    render_scenario(sc, o->render, o->out);
    out.emit({{"scenario", sc.name}, {"picture", o->out}}, [&] { std::cout << "wrote " << o->out << "\n"; });
    return 0;
  });
}

}  // namespace interplay::app
