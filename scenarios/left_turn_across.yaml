# An unprotected left turn from the priority road across two oncoming lanes: NHTSA's pre-crash
# typology's "left turn across path, opposite direction" (LTAP/OD; Najm, Smith & Yanagisawa 2007),
# the most frequent junction conflict there. The geometry is the intersection scenario's
# (4-way priority junction centred at (0, 100), 3.2 m lanes), the roles swapped: the ego drives
# east on the two-lane major road in its inner lane and turns left onto the minor road north,
# giving way to two lanes of westbound traffic.
name: left_turn_across
description: unprotected left turn from the major road across two lanes of oncoming traffic

network:
  lane_width_m: 3.2
  speed_limit_mps: 13.89
  roads:
    - {id: from_south, start: {x: 1.6, y: 60.0}, heading_deg: 90, lanes: 1, segments: [{straight: 29.6}]}
    - {id: to_north, start: {x: 1.6, y: 110.4}, heading_deg: 90, lanes: 1, segments: [{straight: 29.6}]}
    - {id: from_north, start: {x: -1.6, y: 140.0}, heading_deg: -90, lanes: 1, segments: [{straight: 29.6}]}
    - {id: to_south, start: {x: -1.6, y: 89.6}, heading_deg: -90, lanes: 1, segments: [{straight: 29.6}]}
    - {id: from_east, start: {x: 80.0, y: 104.8}, heading_deg: 180, lanes: 2, segments: [{straight: 72.8}]}
    - {id: to_west, start: {x: -7.2, y: 104.8}, heading_deg: 180, lanes: 2, segments: [{straight: 72.8}]}
    - {id: from_west, start: {x: -80.0, y: 95.2}, heading_deg: 0, lanes: 2, segments: [{straight: 72.8}]}
    - {id: to_east, start: {x: 7.2, y: 95.2}, heading_deg: 0, lanes: 2, segments: [{straight: 72.8}]}
  junctions:
    - id: centre
      major_roads: [from_east, from_west]
      speed_limits: {straight_mps: 13.89, left_mps: 8.67, right_mps: 6.51}
      connections:
        - {from: from_south/0, to: to_west/1}
        - {from: from_south/0, to: to_north/0}
        - {from: from_south/0, to: to_east/0}
        - {from: from_north/0, to: to_east/1}
        - {from: from_north/0, to: to_south/0}
        - {from: from_north/0, to: to_west/0}
        - {from: from_east/0, to: to_west/0}
        - {from: from_east/0, to: to_north/0}
        - {from: from_east/1, to: to_west/1}
        - {from: from_east/1, to: to_south/0}
        - {from: from_west/0, to: to_east/0}
        - {from: from_west/0, to: to_south/0}
        - {from: from_west/1, to: to_east/1}
        - {from: from_west/1, to: to_north/0}

traffic:
  # Both oncoming lanes always run, denser than the intersection scenario's flows; 1 to 3 of the
  # other routes join them.
  flows:
    - {id: e_straight_outer, from: from_east/0, to: to_west/0, rate_vph: [500, 900], spacing: random, begin_s: [0, 3], lane_changes: false}
    - {id: e_straight_inner, from: from_east/1, to: to_west/1, rate_vph: [500, 900], spacing: random, begin_s: [0, 3], lane_changes: false}
    - {id: e_right, from: from_east/0, to: to_north/0, rate_vph: [100, 300], spacing: random, begin_s: [0, 3]}
    - {id: w_straight_outer, from: from_west/0, to: to_east/0, rate_vph: [200, 500], spacing: random, begin_s: [0, 3], lane_changes: false}
    - {id: s_straight, from: from_south/0, to: to_north/0, rate_vph: [100, 300], spacing: random, begin_s: [0, 3]}
    - {id: n_straight, from: from_north/0, to: to_south/0, rate_vph: [100, 300], spacing: random, begin_s: [0, 3]}

ego:
  start: {x: -70.0, y: 98.4}    # 10 m into the eastbound inner lane
  heading_deg: 0
  speed_mps: 13.89
  start_time_s: 8.0
  goal: {x: 1.6, y: 140.0}      # the end of the northbound minor road
  goal_radius_m: 2.0
