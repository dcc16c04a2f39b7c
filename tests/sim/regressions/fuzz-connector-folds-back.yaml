# Unprotected left turn from a minor road (the paper's SMARTS scenario 1_to_2lane_left_turn_c).
# A 4-way priority junction centred at (0, 100); box x in [-7.2, 7.2], y in [89.6, 110.4].
# Roads are one-way; each road's start point is the centre of its lane 0 (rightmost).
name: intersection
description: unprotected left turn from the 1-lane minor road onto the 2-lane major road

network:
  lane_width_m: 3.2
  speed_limit_mps: 13.89
  roads:
    # Vertical (minor) road, one lane each way.
    - {id: from_south, start: {x: 1.6, y: 60.0}, heading_deg: 90, lanes: 1, segments: [{straight: 29.6}]}
    - {id: to_north, start: {x: 1.6, y: 110.4}, heading_deg: 90, lanes: 1, segments: [{straight: 29.6}]}
    - {id: from_north, start: {x: -1.6, y: 140.0}, heading_deg: -90, lanes: 1, segments: [{straight: 58.6}]}
    - {id: to_south, start: {x: -1.6, y: 89.6}, heading_deg: -90, lanes: 1, segments: [{straight: 29.6}]}
    # Horizontal (major) road, two lanes each way: westbound lane 0 (outer) y = 104.8, lane 1 y = 101.6;
    # eastbound lane 0 (outer) y = 95.2, lane 1 y = 98.4.
    - {id: from_east, start: {x: 50.0, y: 104.8}, heading_deg: 180, lanes: 2, segments: [{straight: 42.8}]}
    - {id: to_west, start: {x: -7.2, y: 104.8}, heading_deg: 180, lanes: 2, segments: [{straight: 42.8}]}
    - {id: from_west, start: {x: -50.0, y: 95.2}, heading_deg: 0, lanes: 2, segments: [{straight: 42.8}]}
    - {id: to_east, start: {x: 7.2, y: 95.2}, heading_deg: 0, lanes: 2, segments: [{straight: 42.8}]}
  junctions:
    - id: centre
      major_roads: [from_east, from_west]   # their straight and right movements have priority
      speed_limits: {straight_mps: 13.89, left_mps: 8.67, right_mps: 6.51}
      connections:
        # From the south (the ego's approach): left into the westbound inner lane, straight, right.
        - {from: from_south/0, to: to_west/1}
        - {from: from_south/0, to: to_north/0}
        - {from: from_south/0, to: to_east/0}
        # From the north: left into the eastbound inner lane, straight, right.
        - {from: from_north/0, to: to_east/1}
        - {from: from_north/0, to: to_south/0}
        - {from: from_north/0, to: to_west/0}
        # Westbound: outer lane straight and right, inner lane straight and left.
        - {from: from_east/0, to: to_west/0}
        - {from: from_east/0, to: to_north/0}
        - {from: from_east/1, to: to_west/1}
        - {from: from_east/1, to: to_south/0}
        # Eastbound: outer lane straight and right, inner lane straight and left.
        - {from: from_west/0, to: to_east/0}
        - {from: from_west/0, to: to_south/0}
        - {from: from_west/1, to: to_east/1}
        - {from: from_west/1, to: to_nortg/0}

traffic:
  # SMARTS used 1-4 of these 14 routes per traffic file, every combination equally likely (1470 files).
  select: {min: 1, max: 4}
  flows:
    - {id: s_straight, from: from_south/0, to: to_north/0, rate_vph: [300, 600], spacing: even, begin_s: [0, 3]}
    - {id: n_straight, from: from_north/0, to: to_south/0, rate_vph: [300, 600], spacing: even, begin_s: [0, 3]}
    - {id: e_straight_outer, from: from_east/0, to: to_west/0, rate_vph: [300, 600], spacing: even, begin_s: [0, 3]}
    - {id: e_straight_inner, from: from_east/1, to: to_west/1, rate_vph: [300, 600], spacing: even, begin_s: [0, 3]}
     