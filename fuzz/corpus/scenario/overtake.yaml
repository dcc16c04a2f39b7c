# Pass a column of slow cars and return (the paper's SMARTS scenario 3lane_overtake).
# One straight eastbound road, x 0 -> 200, lanes at y = 96.8, 100.0, 103.2.
name: overtake
description: pass a column of slow cars in lane 0 and return to it before the road ends

network:
  lane_width_m: 3.2
  speed_limit_mps: 13.89
  roads:
    - {id: road, start: {x: 0.0, y: 96.8}, heading_deg: 0, lanes: 3, segments: [{straight: 200.0}]}

traffic:
  flows:
    - id: slow_column
      from: road/0
      to: road/0
      rate_vph: [600, 1200]
      spacing: random
      begin_s: [0, 5]
      speed_cap_mps: 10.0       # slow against the 13.89 limit
      lane_changes: false
      driver:
        idm:
          # SMARTS draws the column's min gap from N(4, 1.2) once, when it builds the scenario, and
          # writes one vType: every car of the column has the same, 3.79 m.
          min_gap_m: 3.79

ego:
  start: {x: 10.0, y: 96.8}     # lane 0; it often takes over a slow car
  heading_deg: 0
  speed_mps: 13.89
  start_time_s: 17.0
  goal: {x: 200.0, y: 96.8}     # end of lane 0
  goal_radius_m: 2.0
