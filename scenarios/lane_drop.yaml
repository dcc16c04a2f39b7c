# A lane drop: two lanes zip into one (a work zone or a road narrowing). Both lanes run to the
# end of the wider road and are joined into the single lane by a junction of equal-rank movements,
# so the cars take turns, first come first served: the zip merge that SUMO's zipper junction models
# and that German traffic law (StVO section 7(4), "Reissverschlussverfahren") prescribes, where the
# car in the ending lane goes at the end of it rather than early. interplay's merge rule lets a car
# follow the one on the other connector that is closer to the merge point. The ego starts in
# lane 1.
name: lane_drop
description: two lanes zip into one; merge in turn at the end of the lane

network:
  lane_width_m: 3.5
  speed_limit_mps: 13.89
  roads:
    - {id: wide, start: {x: 0.0, y: 0.0}, heading_deg: 0, lanes: 2, segments: [{straight: 180.0}]}
    - {id: narrow, start: {x: 200.0, y: 1.75}, heading_deg: 0, lanes: 1, segments: [{straight: 150.0}]}
  junctions:
    - id: zip
      speed_limits: {straight_mps: 11.11, left_mps: 11.11, right_mps: 11.11}
      connections:
        - {from: wide/0, to: narrow/0}
        - {from: wide/1, to: narrow/0}

traffic:
  flows:
    - {id: lane0, from: wide/0, to: narrow/0, rate_vph: [400, 750], spacing: random, begin_s: [0, 3], lane_changes: false}
    - {id: lane1, from: wide/1, to: narrow/0, rate_vph: [300, 650], spacing: random, begin_s: [0, 3], lane_changes: false}

ego:
  start: {x: 10.0, y: 3.5}      # lane 1, 10 m in
  heading_deg: 0
  speed_mps: 13.89
  start_time_s: 15.0
  goal: {x: 350.0, y: 1.75}     # the end of the single lane
  goal_radius_m: 2.0
