# A dense on-ramp, after highway-env's merge-v0 (Leurent 2018): a two-lane road of 4 m lanes, an
# access lane that runs 150 m, converges over 80 m along a sine (amplitude 3.25 m) and runs 80 m
# beside the right lane before it ends; here in y-up coordinates, the main road eastbound with
# lane 0 (right) at y = -4 and lane 1 at y = 0. highway-env puts the ego on the main road; here it
# is the merging car, into traffic denser than the merge scenario's, with other ramp cars ahead.
name: on_ramp
description: merge from an on-ramp into the right lane of a dense two-lane road

network:
  lane_width_m: 4.0
  speed_limit_mps: 22.22
  roads:
    - {id: main_a, start: {x: 0.0, y: -4.0}, heading_deg: 0, lanes: 2, segments: [{straight: 230.0}], next: main_b}
    - {id: main_b, start: {x: 230.0, y: -4.0}, heading_deg: 0, lanes: 2, segments: [{straight: 80.0}], next: main_c}
    - {id: main_c, start: {x: 310.0, y: -4.0}, heading_deg: 0, lanes: 2, segments: [{straight: 150.0}]}
    # The access lane: 150 m straight, then highway-env's sine, sampled every 5 m, to y = -8.
    - id: ramp
      start: {x: 0.0, y: -14.5}
      heading_deg: 0
      lanes: 1
      segments:
        - straight: 150.0
        - polyline: [[155, -14.4376], [160, -14.2526], [165, -13.9523], [170, -13.5481], [175, -13.0556], [180, -12.4937],
                     [185, -11.884], [190, -11.25], [195, -10.616], [200, -10.0063], [205, -9.4444], [210, -8.9519],
                     [215, -8.5477], [220, -8.2474], [225, -8.0624], [230, -8.0]]
      next: accel
    - {id: accel, start: {x: 230.0, y: -8.0}, heading_deg: 0, lanes: 1, segments: [{straight: 80.0}]}
  lane_links:
    - {lane: accel/0, left: main_b/0, change_allowed: true}

traffic:
  flows:
    - {id: lane0, from: main_a/0, to: main_c/0, rate_vph: [1000, 1600], spacing: random, begin_s: [0, 3], lane_changes: false}
    - {id: lane1, from: main_a/1, to: main_c/1, rate_vph: [800, 1400], spacing: random, begin_s: [0, 3], lane_changes: false}
    - {id: ramp_cars, from: ramp/0, to: main_c/0, rate_vph: [150, 400], spacing: random, begin_s: [0, 3]}

ego:
  start: {x: 10.0, y: -14.5}    # on the ramp, 10 m in
  heading_deg: 0
  speed_mps: 16.67
  start_time_s: 20.0
  goal: {x: 450.0, y: -4.0}     # the right lane, 10 m before its end (a step at 22 m/s is 2.2 m)
  goal_radius_m: 2.0
