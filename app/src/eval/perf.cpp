#include "eval/perf.hpp"

namespace interplay::app {

nlohmann::json to_json(const FrenetPerf& p) {
  return {{"queries", p.queries},
          {"on_lane_queries_per_s", p.on_lane_per_s},
          {"anywhere_queries_per_s", p.anywhere_per_s},
          {"max_roundtrip_error_m", p.max_roundtrip_error_m},
          {"miss_fraction", p.miss_fraction}};
}

nlohmann::json to_json(const SimPerf& p) {
  return {{"vehicles", p.vehicles},
          {"road_length_m", p.road_length_m},
          {"steps", p.steps},
          {"collision_checks", p.collisions},
          {"seconds", p.seconds},
          {"steps_per_s", p.steps_per_s},
          {"vehicle_updates_per_s", p.vehicle_updates_per_s},
          {"ns_per_vehicle_update", p.ns_per_vehicle_update},
          {"lane_changes", p.lane_changes},
          {"traffic_collisions", p.traffic_collisions}};
}

}  // namespace interplay::app
