#pragma once
// The one-screen description of a scenario that `interplay validate` prints.

#include <nlohmann/json.hpp>
#include <string>

#include "interplay/sim/scenario.hpp"

namespace interplay::app {

std::string summary_text(const sim::Scenario& scenario);
nlohmann::json summary_json(const sim::Scenario& scenario);

}  // namespace interplay::app
