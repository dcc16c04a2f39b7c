# interplay's planner before it followed the authors' planner.py (issue 9): lane-change-count
# target term, speed in m/s, box-overlap collision, proximity sum, targets capped at the lane limit
# and reached in 3 s, paths on the ego's lane and the lanes beside it, emergency braking at 8 m/s^2.
# On the traffic of its time (commit fe5ed00) `interplay bench --config configs/planner-interplay.yaml`
# reproduced the tables made before that change exactly (the shipped model's card, the README's
# "before calibration" rows); the traffic has changed since (issue 9), so today it gives the earlier
# planner on today's traffic.
planner:
  path_lanes: neighbours
  sampling:
    speed_timing: fixed
    max_speed_mps: 13.89
    cap_at_lane_limit: true
    emergency_decel_mps2: 8
  cost:
    features: interplay
