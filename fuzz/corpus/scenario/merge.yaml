# From an on-ramp to the leftmost of 3 lanes (the paper's SMARTS scenario 3lane_merge_single_agent).
# Main road eastbound, lanes at y = 96.8 (lane 0), 100.0, 103.2; the ramp's acceleration lane runs
# beside lane 0 through the merge area (x 96.0 -> 166.33) and ends there.
name: merge
description: merge from an on-ramp across all three lanes to the leftmost lane

network:
  lane_width_m: 3.2
  speed_limit_mps: 13.89
  roads:
    - {id: main_up, start: {x: 42.35, y: 96.8}, heading_deg: 0, lanes: 3, segments: [{straight: 53.65}], next: main_merge}
    - {id: main_merge, start: {x: 96.0, y: 96.8}, heading_deg: 0, lanes: 3, segments: [{straight: 70.33}], next: main_down}
    - {id: main_down, start: {x: 166.33, y: 96.8}, heading_deg: 0, lanes: 3, segments: [{straight: 70.34}]}
    # The ramp: 59.75 m, 4.0 m wide, from (39.23, 75.98) at 24 deg to (96.0, 93.51) heading east:
    # a gentle arc then a tighter one (fitted to those end points and that length).
    - id: ramp
      start: {x: 39.23, y: 75.98}
      heading_deg: 24
      lanes: 1
      lane_width_m: 4.0
      segments:
        - arc: {radius_m: 338.26688, angle_deg: -7.504148}
        - arc: {radius_m: 53.650954, angle_deg: -16.495852}
      next: accel
    - {id: accel, start: {x: 96.0, y: 93.51}, heading_deg: 0, lanes: 1, segments: [{straight: 70.33}]}
  lane_links:
    - {lane: accel/0, left: main_merge/0, change_allowed: true}

traffic:
  # 2 or 3 of the 3 lanes per episode; main-road cars keep their lane to the end. No ramp traffic.
  select: {min: 2, max: 3}
  flows:
    - {id: lane0, from: main_up/0, to: main_down/0, rate_vph: [600, 1200], spacing: random, begin_s: [0, 5], lane_changes: false}
    - {id: lane1, from: main_up/1, to: main_down/1, rate_vph: [600, 1200], spacing: random, begin_s: [0, 5], lane_changes: false}
    - {id: lane2, from: main_up/2, to: main_down/2, rate_vph: [600, 1200], spacing: random, begin_s: [0, 5], lane_changes: false}

ego:
  start: {x: 48.40, y: 79.97}   # on the ramp, 10 m in
  speed_mps: 13.89
  start_time_s: 15.0
  goal: {x: 236.67, y: 103.2}   # end of lane 2 (leftmost)
  goal_radius_m: 2.0
