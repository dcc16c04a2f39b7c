#pragma once
// `--set traffic.driver.KEY=VALUE` / `traffic.vehicle.KEY=VALUE` (calibrate, bench): a traffic
// value for every scenario, applied after the files, so the same option can be tried on every
// scenario without copying the files.

#include <string>
#include <vector>

#include "interplay/sim/scenario.hpp"

namespace interplay::app {

/// Whether an assignment is a traffic one ("traffic." prefix).
bool is_traffic_assignment(const std::string& assignment);

/// The traffic assignments among `sets` applied to a loaded scenario: the traffic's defaults and
/// every flow's driver (a flow's own value in the file is overridden too: the assignment comes
/// after the files), or the vehicle. Other assignments are left alone; a traffic one that is
/// neither traffic.driver.* nor traffic.vehicle.*, or an unknown key or a bad value, throws naming
/// the assignment.
sim::Scenario with_traffic_sets(sim::Scenario sc, const std::vector<std::string>& sets);

}  // namespace interplay::app
