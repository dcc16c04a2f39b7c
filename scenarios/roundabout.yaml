# A two-lane roundabout with four legs, after highway-env's roundabout-v0 (Leurent 2018): ring
# lane centres at 20 and 24 m from the centre (0, 0), driven counter-clockwise; each leg has one
# entry and one exit lane 5 m either side of its axis. Generated numbers: each leg's junction cuts
# the ring 20 deg either side of the leg; ring pieces are 50 deg arcs of the outer lane (radius 24).
# Entering cars yield to both ring lanes (minor approach, ring major); highway-env's sine-shaped
# access lanes are straight radial roads here, 100 m long (highway-env: 170 m).
name: roundabout
description: enter a two-lane roundabout from the south, yield to the ring, and leave to the north

network:
  lane_width_m: 4.0
  speed_limit_mps: 13.89
  roads:
    - {id: ring_s, start: {x: 8.208, y: -22.553}, heading_deg: 20, lanes: 2, speed_limit_mps: 8.33, segments: [{arc: {radius_m: 24.0, angle_deg: 50}}]}
    - {id: ring_e, start: {x: 22.553, y: 8.208}, heading_deg: 110, lanes: 2, speed_limit_mps: 8.33, segments: [{arc: {radius_m: 24.0, angle_deg: 50}}]}
    - {id: ring_n, start: {x: -8.208, y: 22.553}, heading_deg: 200, lanes: 2, speed_limit_mps: 8.33, segments: [{arc: {radius_m: 24.0, angle_deg: 50}}]}
    - {id: ring_w, start: {x: -22.553, y: -8.208}, heading_deg: 290, lanes: 2, speed_limit_mps: 8.33, segments: [{arc: {radius_m: 24.0, angle_deg: 50}}]}
    - {id: in_s, start: {x: 5, y: -132}, heading_deg: 90, lanes: 1, segments: [{straight: 100}]}
    - {id: out_s, start: {x: -5, y: -32}, heading_deg: -90, lanes: 1, segments: [{straight: 100}]}
    - {id: in_e, start: {x: 132, y: 5}, heading_deg: 180, lanes: 1, segments: [{straight: 100}]}
    - {id: out_e, start: {x: 32, y: -5}, heading_deg: 0, lanes: 1, segments: [{straight: 100}]}
    - {id: in_n, start: {x: -5, y: 132}, heading_deg: -90, lanes: 1, segments: [{straight: 100}]}
    - {id: out_n, start: {x: 5, y: 32}, heading_deg: 90, lanes: 1, segments: [{straight: 100}]}
    - {id: in_w, start: {x: -132, y: -5}, heading_deg: 0, lanes: 1, segments: [{straight: 100}]}
    - {id: out_w, start: {x: -32, y: 5}, heading_deg: 180, lanes: 1, segments: [{straight: 100}]}
  junctions:
    - id: s
      major_roads: [ring_w]
      turn_threshold_deg: 45             # the ring's 40 deg through movement is straight
      speed_limits: {straight_mps: 8.33, left_mps: 6.51, right_mps: 6.51}
      connections:
        - {from: ring_w/0, to: ring_s/0}
        - {from: ring_w/1, to: ring_s/1}
        - {from: ring_w/0, to: out_s/0}
        - {from: in_s/0, to: ring_s/0}
    - id: e
      major_roads: [ring_s]
      turn_threshold_deg: 45             # the ring's 40 deg through movement is straight
      speed_limits: {straight_mps: 8.33, left_mps: 6.51, right_mps: 6.51}
      connections:
        - {from: ring_s/0, to: ring_e/0}
        - {from: ring_s/1, to: ring_e/1}
        - {from: ring_s/0, to: out_e/0}
        - {from: in_e/0, to: ring_e/0}
    - id: n
      major_roads: [ring_e]
      turn_threshold_deg: 45             # the ring's 40 deg through movement is straight
      speed_limits: {straight_mps: 8.33, left_mps: 6.51, right_mps: 6.51}
      connections:
        - {from: ring_e/0, to: ring_n/0}
        - {from: ring_e/1, to: ring_n/1}
        - {from: ring_e/0, to: out_n/0}
        - {from: in_n/0, to: ring_n/0}
    - id: w
      major_roads: [ring_n]
      turn_threshold_deg: 45             # the ring's 40 deg through movement is straight
      speed_limits: {straight_mps: 8.33, left_mps: 6.51, right_mps: 6.51}
      connections:
        - {from: ring_n/0, to: ring_w/0}
        - {from: ring_n/1, to: ring_w/1}
        - {from: ring_n/0, to: out_w/0}
        - {from: in_w/0, to: ring_w/0}


traffic:
  # highway-env spawns cars on every access road with random destinations; here 3 to 6 of the 12
  # entry-exit routes run per episode, every subset equally likely.
  select: {min: 3, max: 6}
  flows:
    - {id: s_to_e, from: in_s/0, to: out_e/0, rate_vph: [200, 450], spacing: random, begin_s: [0, 5]}
    - {id: s_to_n, from: in_s/0, to: out_n/0, rate_vph: [200, 450], spacing: random, begin_s: [0, 5]}
    - {id: s_to_w, from: in_s/0, to: out_w/0, rate_vph: [200, 450], spacing: random, begin_s: [0, 5]}
    - {id: e_to_s, from: in_e/0, to: out_s/0, rate_vph: [200, 450], spacing: random, begin_s: [0, 5]}
    - {id: e_to_n, from: in_e/0, to: out_n/0, rate_vph: [200, 450], spacing: random, begin_s: [0, 5]}
    - {id: e_to_w, from: in_e/0, to: out_w/0, rate_vph: [200, 450], spacing: random, begin_s: [0, 5]}
    - {id: n_to_s, from: in_n/0, to: out_s/0, rate_vph: [200, 450], spacing: random, begin_s: [0, 5]}
    - {id: n_to_e, from: in_n/0, to: out_e/0, rate_vph: [200, 450], spacing: random, begin_s: [0, 5]}
    - {id: n_to_w, from: in_n/0, to: out_w/0, rate_vph: [200, 450], spacing: random, begin_s: [0, 5]}
    - {id: w_to_s, from: in_w/0, to: out_s/0, rate_vph: [200, 450], spacing: random, begin_s: [0, 5]}
    - {id: w_to_e, from: in_w/0, to: out_e/0, rate_vph: [200, 450], spacing: random, begin_s: [0, 5]}
    - {id: w_to_n, from: in_w/0, to: out_n/0, rate_vph: [200, 450], spacing: random, begin_s: [0, 5]}

ego:
  start: {x: 5.0, y: -122.0}    # 10 m into the southern entry
  heading_deg: 90
  speed_mps: 8.33
  start_time_s: 20.0
  goal: {x: 5.0, y: 132.0}      # the end of the northern exit: half way round
  goal_radius_m: 2.0
