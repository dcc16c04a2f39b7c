// `interplay export-sumo`: a scenario and one seed's drawn flows as SUMO input (docs/sumo-export.md).

#include <cstdio>
#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "core/process.hpp"
#include "interplay/sim/scenario.hpp"
#include "interplay/sim/sumo_export.hpp"
#include "interplay/sim/world.hpp"

namespace interplay::app {

void add_export_sumo(CLI::App& cli, Commands& c) {
  struct Opts {
    std::string file, out_dir;
    std::uint64_t seed = 0;
    double end_s = -1.0;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = cli.add_subcommand("export-sumo", "the scenario and one seed's drawn flows as SUMO input (plain XML, routes, .sumocfg)");
  shipped_data(cmd->add_option("scenario", o->file, "scenario YAML")->required());
  cmd->add_option("--seed", o->seed, "the episode seed whose flows are exported")->check(seed_validator());
  cmd->add_option("-o,--out", o->out_dir, "output folder")->required();
  cmd->add_option("--end", o->end_s, "seconds of traffic (default: the ego's start time plus an episode's length)")
      ->check(CLI::Range(1.0, 1e6));
  c.add(cmd, [o, &out = c.out] {
    auto sc = std::make_shared<const sim::Scenario>(sim::load_scenario(o->file));
    const double end_s = o->end_s > 0 ? o->end_s : sc->ego.start_time_s + sc->simulation.episode_steps * sc->simulation.step_s;
    // The flows an episode with this seed draws (the world draws them when it is made).
    const sim::World world(sc, o->seed);
    const std::string name = sc->name;
    const sim::SumoExport x = sim::export_sumo(*sc, world.flows(), name, end_s);
    const std::filesystem::path dir(o->out_dir);
    std::vector<std::string> files;
    const auto put = [&](const std::string& suffix, const std::string& text) {
      write_file((dir / (name + suffix)).string(), text);
      files.push_back(name + suffix);
    };
    put(".nod.xml", x.nodes);
    put(".edg.xml", x.edges);
    put(".con.xml", x.connections);
    put(".rou.xml", x.routes);
    put(".sumocfg", x.config);
    // netconvert builds the .net.xml the .sumocfg reads, where SUMO is installed.
    const std::string netconvert = find_on_path("netconvert");
    std::string net_status = "netconvert not found: build the network with netconvert --node-files ... (docs/sumo-export.md)";
    bool net_ok = false;
    if (!netconvert.empty()) {
      const int rc = build_sumo_network(netconvert, dir, name);
      if (rc != 0)
        throw std::runtime_error(o->file + ": netconvert failed (exit " + std::to_string(rc) + "), see " + (dir / "netconvert.log").string());
      net_ok = true;
      net_status = "built " + name + ".net.xml with netconvert";
      files.push_back(name + ".net.xml");
    }
    nlohmann::json flows = nlohmann::json::array();
    for (const auto& f : world.flows())
      flows.push_back({{"flow", sc->traffic.flows[static_cast<std::size_t>(f.flow)].id}, {"rate_vph", f.rate_vph}, {"begin_s", f.begin_s}});
    out.emit({{"scenario", sc->name}, {"seed", o->seed}, {"folder", o->out_dir}, {"files", files}, {"flows", flows},
              {"end_s", end_s}, {"net_built", net_ok}},
             [&] {
               std::cout << sc->name << ", seed " << o->seed << ": " << flows.size() << " flows until " << end_s << " s\n";
               for (const auto& f : flows)
                 std::cout << "  " << f["flow"].get<std::string>() << ": " << f["rate_vph"].get<double>() << " veh/h from "
                           << f["begin_s"].get<double>() << " s\n";
               std::cout << "wrote " << o->out_dir << "/{";
               for (std::size_t i = 0; i < files.size(); ++i) std::cout << (i ? "," : "") << files[i];
               std::cout << "}\n" << net_status << "\n";
               if (net_ok) std::cout << "run: sumo -c " << (dir / (name + ".sumocfg")).string() << " --fcd-output fcd.xml\n";
             });
    return 0;
  });
}

}  // namespace interplay::app
