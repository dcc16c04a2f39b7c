// `interplay import-sumo`: a SUMO network (and its flows) as a scenario file (docs/import-sumo.md).

#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "interplay/sim/files.hpp"
#include "interplay/sim/scenario.hpp"
#include "interplay/sim/sumo_import.hpp"

namespace interplay::app {

void add_import_sumo(CLI::App& cli, Commands& c) {
  struct Opts {
    std::string net, routes, ego_from, ego_to, name, out;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = cli.add_subcommand("import-sumo", "a SUMO network (.net.xml) and its flows as an interplay scenario file");
  cmd->add_option("network", o->net, "SUMO network (.net.xml, as netconvert writes it)")->required();
  cmd->add_option("--routes", o->routes, "SUMO routes or flows file (.rou.xml): its <flow> elements become the scenario's flows");
  cmd->add_option("--ego-from", o->ego_from, "the ego's start lane: road/lane or SUMO's EDGE_INDEX");
  cmd->add_option("--ego-to", o->ego_to, "the ego's goal lane (the goal is 10 m before its end)");
  cmd->add_option("--name", o->name, "the scenario's name (default: the network file's name)");
  cmd->add_option("-o,--out", o->out, "the scenario file to write")->required();
  c.add(cmd, [o, &out = c.out, &log = c.log] {
    sim::SumoImportOptions opt;
    opt.net_file = o->net;
    opt.routes_file = o->routes;
    opt.ego_from = o->ego_from;
    opt.ego_to = o->ego_to;
    opt.name = o->name;
    if (opt.name.empty()) {
      opt.name = std::filesystem::path(o->net).filename().string();
      for (const char* suffix : {".xml", ".net"})
        if (opt.name.size() > std::char_traits<char>::length(suffix) && opt.name.ends_with(suffix))
          opt.name.resize(opt.name.size() - std::char_traits<char>::length(suffix));
    }
    const std::string net = sim::read_file(o->net);
    std::string routes;
    if (!o->routes.empty()) routes = sim::read_file(o->routes);
    const sim::SumoImport x = sim::import_sumo(net, o->routes.empty() ? nullptr : &routes, opt);
    // The file is only kept when it loads: an import interplay cannot build is this command's error.
    const std::filesystem::path tmp = o->out + ".part";
    write_file(tmp.string(), x.yaml);
    try {
      const sim::Scenario sc = sim::load_scenario(tmp.string());
      (void)sc;
    } catch (const std::exception& e) {
      std::filesystem::remove(tmp);
      // The message names the file it would have been, not the temporary one.
      std::string what = e.what();
      for (std::size_t at; (at = what.find(tmp.string())) != std::string::npos;) what.replace(at, tmp.string().size(), o->out);
      throw std::runtime_error(o->net + ": the imported scenario does not build in interplay (nothing written): " + what);
    }
    std::filesystem::rename(tmp, o->out);
    for (const std::string& n : x.notes) log.warn(n);
    out.emit({{"network", o->net}, {"routes", o->routes}, {"scenario", o->out}, {"roads", x.roads}, {"junctions", x.junctions},
              {"connections", x.connections}, {"continuations", x.continuations}, {"flows", x.flows}, {"notes", x.notes}},
             [&] {
               std::cout << o->net << ": " << x.roads << " roads (" << x.continuations << " continued lane for lane), " << x.junctions
                         << " junctions with " << x.connections << " connections, " << x.flows << " flows\n"
                         << "wrote " << o->out << " (it validates; interplay validate " << o->out << " --params shows it all)\n";
             });
    return 0;
  });
}

}  // namespace interplay::app
