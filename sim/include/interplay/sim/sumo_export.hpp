#pragma once
// A scenario and one episode's drawn flows as SUMO input, so the same traffic can be run in SUMO
// (`interplay export-sumo`, docs/sumo-export.md): plain-XML nodes, edges and connections for
// netconvert, the flows as SMARTS writes them (Krauss vTypes, departSpeed="max", probability or
// vehsPerHour), and a .sumocfg with 0.1 s steps.

#include <string>
#include <vector>

#include "interplay/sim/scenario.hpp"
#include "interplay/sim/world.hpp"

namespace interplay::sim {

struct SumoExport {
  std::string nodes;        ///< NAME.nod.xml
  std::string edges;        ///< NAME.edg.xml
  std::string connections;  ///< NAME.con.xml
  std::string routes;       ///< NAME.rou.xml
  std::string config;       ///< NAME.sumocfg (reads NAME.net.xml and NAME.rou.xml)
};

/// `flows`: an episode's realisation (World::flows()); `name`: the files' base name; `end_s`:
/// when the flows stop and the simulation ends.
SumoExport export_sumo(const Scenario& scenario, const std::vector<FlowRealisation>& flows, const std::string& name,
                       double end_s);

}  // namespace interplay::sim
