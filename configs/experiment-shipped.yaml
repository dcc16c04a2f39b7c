# Tables 1 and 2 from what is shipped, nothing trained (minutes on 2 cores):
#   interplay experiment configs/experiment-shipped.yaml -o runs/shipped
# Every shipped model and policy: ours and both ablations (models/), the RL baselines (models/rl/).
scenarios: [scenarios/intersection.yaml, scenarios/merge.yaml, scenarios/overtake.yaml]
test_seeds: "0-49"
# The traffic every shipped model and table comes from: the defaults before the calibration against
# SUMO was completed (issue 9; docs/sumo-export.md). Today's defaults are the calibrated traffic, C;
# these values give the earlier traffic back, episode for episode.
traffic_sets:
  - traffic.driver.idm.time_headway_s=0.95
  - traffic.driver.idm.brake_onset=0.5
  - traffic.driver.idm.late_braking=false
  - traffic.driver.idm.krauss_release=false
  - traffic.driver.idm.krauss_insertion=false
  - traffic.driver.idm.krauss_safe_speed=false
  - traffic.driver.junction.foe_visibility_m=0
  - traffic.driver.junction.adjacent_approach_only=false
  - traffic.driver.junction.wait_in_box=false
  - traffic.driver.idm.krauss_update=euler
  - traffic.driver.idm.dawdle_on_bounds=false
  - traffic.driver.junction.ego_seen_in_zone_only=false
  # and the world's: traffic saw the ego on the lane under its centre (world.ego_lane, now front)
  - world.ego_lane=centre
cvtr: true
ours: {fixed: models/interplay.ipred}
no_interaction: {fixed: models/ablations/no_interaction.ipred}
no_exploration: {fixed: models/ablations/no_exploration.ipred}
ppo: {fixed: models/rl/ppo.policy.pt}
sac: {fixed: models/rl/sac.policy.pt}
td3: {fixed: models/rl/td3.policy.pt}
