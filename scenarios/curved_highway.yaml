# A curved three-lane highway with cut-ins ahead of the ego: the cut-in of Euro NCAP's AEB / LSS
# protocols and of ISO 22839's forward-collision tests (a car from the next lane moving in ahead of
# the subject vehicle), in the traffic of highway-env's highway-v0 (3 lanes, a mix of speeds, IDM
# and MOBIL drivers). The road bends left then right: 150 m straight, 250 m of a 500 m radius
# (28.6 deg), 100 m straight, the same bend back, 150 m straight (lane 0's centre line). A slow
# column in lane 0 (capped at 15 m/s, keeping its lane) holds up faster cars behind it that pull
# out into lane 1, and impolite drivers in lane 2 move right into lane 1: both cut in ahead of the
# ego, which cruises in lane 1 to its end. Every car that changes lanes ends in lane 1, so one that
# cannot get there stops at the end of another lane, not in the ego's.
name: curved_highway
description: a curved three-lane highway; cars from both neighbouring lanes cut in ahead of the ego

simulation:
  episode_steps: 1200           # 120 s: 900 m at the limit takes 41 s, behind the cut-ins far longer

network:
  lane_width_m: 3.5
  speed_limit_mps: 22.22
  roads:
    - id: highway
      start: {x: 0.0, y: 0.0}
      heading_deg: 0
      lanes: 3
      segments:
        - straight: 150.0
        - arc: {radius_m: 500.0, angle_deg: 28.6479}
        - straight: 100.0
        - arc: {radius_m: 500.0, angle_deg: -28.6479}
        - straight: 150.0

traffic:
  flows:
    - id: slow_column
      from: highway/0
      to: highway/0
      rate_vph: [300, 600]
      spacing: random
      begin_s: [0, 3]
      speed_cap_mps: 15.0
      lane_changes: false
    # Faster cars entering behind the column, bound for lane 1: they pull out when it has room.
    - id: lane0_fast
      from: highway/0
      to: highway/1
      rate_vph: [300, 600]
      spacing: random
      begin_s: [0, 3]
      driver: {mobil: {politeness: {uniform: [0.0, 0.1]}, threshold_mps2: 0.1}}
    # Lane 2's drivers, bound for lane 1, move right as soon as it has room, and are not polite.
    - id: lane2_keep_right
      from: highway/2
      to: highway/1
      rate_vph: [300, 600]
      spacing: random
      begin_s: [0, 3]
      driver: {mobil: {politeness: {uniform: [0.0, 0.1]}, threshold_mps2: 0.1, keep_right_bias_mps2: {uniform: [0.3, 0.6]}}}
    - {id: lane1, from: highway/1, to: highway/1, rate_vph: [300, 600], spacing: random, begin_s: [0, 3]}

ego:
  start: {x: 10.0, y: 3.5}      # lane 1, 10 m in
  heading_deg: 0
  speed_mps: 20.0
  start_time_s: 15.0
  goal: {x: 857.18, y: 173.86}  # lane 1, 10 m before its end (at 22 m/s a step is 2.2 m: the end itself
                                # is off the road before the centre is within the radius)
  goal_radius_m: 2.0
