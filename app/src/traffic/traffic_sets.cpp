#include "traffic/traffic_sets.hpp"

#include <stdexcept>

#include "interplay/sim/config.hpp"

namespace interplay::app {

bool is_traffic_assignment(const std::string& a) { return a.rfind("traffic.", 0) == 0; }

sim::Scenario with_traffic_sets(sim::Scenario sc, const std::vector<std::string>& sets) {
  const std::string driver = "traffic.driver.", vehicle = "traffic.vehicle.";
  for (const std::string& a : sets) {
    if (!is_traffic_assignment(a)) continue;
    if (a.rfind(driver, 0) == 0) {
      sim::apply_assignment(sim::describe(sc.traffic.driver), a.substr(driver.size()), "--set " + a);
      for (sim::FlowSpec& fl : sc.traffic.flows) sim::apply_assignment(sim::describe(fl.driver), a.substr(driver.size()), "--set " + a);
    } else if (a.rfind(vehicle, 0) == 0) {
      sim::apply_assignment(sim::describe(sc.traffic.vehicle), a.substr(vehicle.size()), "--set " + a);
    } else {
      throw std::runtime_error("--set " + a + ": expected traffic.driver.KEY=VALUE or traffic.vehicle.KEY=VALUE "
                               "(interplay validate SCENARIO --params lists them)");
    }
  }
  return sc;
}

}  // namespace interplay::app
