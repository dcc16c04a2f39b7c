# merged configuration of this benchmark
world:  # traffic stepping
  scheme: ballistic  # IDM update: ballistic (stops inside a step), semi-implicit Euler, or ballistic_clamped (SUMO's IDM: the speed clamped at 0, the step's distance (v + v') dt / 2)
  ego_lane: front  # the ego's lane as traffic sees it: front (its front bumper's, as traffic cars'; the default) or centre (under its centre: the world before the retrain)
  lookahead_m: 150  # [m] leaders are searched this far along the route
  junction_range_m: 80  # [m] foes approaching a conflict are considered this far out
  collisions: true  # run the collision checks every step
execution:  # how the ego follows its plan
  mode: bicycle  # bicycle: kinematic bicycle with pure pursuit; target-pose: SMARTS's exact next pose
  wheelbase_m: 2.5  # [m] bicycle: axle distance
  max_accel_mps2: 4  # [m/s^2] bicycle: actuator limit
  max_decel_mps2: 9  # [m/s^2] bicycle: actuator limit
  max_steer_rad: 0.6  # [rad] bicycle: front wheel angle limit
  max_steer_rate_rps: 1.2  # [rad/s] bicycle: steering rate limit
  max_step_m: 2.8  # [m] target-pose: move cap per step (28 m/s at 0.1 s)
planner:  # the sampling planner (paper Section III-A)
  sampling:  # candidate trajectories (Werling et al. 2010)
    accelerations_mps2: [-5, -3, -1, 0, 1, 2, 4]  # [m/s^2] longitudinal targets: v + a T per candidate path
    longitudinal_time_s: 3  # [s] T: targets are v + a T; the speed profile takes at most this long
    speed_timing: reach  # reach: the profile takes (target - v) / a, clipped to [0.1, T] (the authors); fixed: always T
    lateral_rate_mps: 1.5  # [m/s] lateral move time = clip(|d| / rate, min, max)
    lateral_min_time_s: 0.1  # [s] shortest lateral move
    lateral_max_time_s: 3  # [s] longest lateral move
    max_speed_mps: 16  # [m/s] target speeds are clipped to [0, this] (the authors: 16)
    cap_at_lane_limit: false  # also clip target speeds to the lane's speed limit (the authors do not)
    emergency_decel_mps2: 10  # [m/s^2] the emergency braking trajectory (the authors: 10)
  cost:  # the seven-feature cost
    weights:  # weights of the seven features (the paper's)
      target: 1  # distance of the path to the goal
      speed: 0.5  # speed deviation from the limit
      jerk: 0.1  # longitudinal jerk
      lateral_accel: 0.1  # lateral acceleration
      distance_to_agents: 1  # proximity to predicted agents (safety)
      time_to_collision: 5  # time to collision (safety)
      collision: 10  # predicted collision (safety)
    features: authors  # definitions of the features: authors (planner.py of the paper's code) or interplay (the earlier ones)
    route_length_m: 50  # [m] authors: d2g and the Frenet checks use each path's first metres (SMARTS lookahead)
    check_radius_m: 5  # [m] authors: agents farther than this from the plan point are not checked
    collision_s_m: 5  # [m] authors: a collision is |delta s| below this and |delta d| below collision_d_m
    collision_d_m: 2.5  # [m] authors: lateral collision window; also d2a's corridor
    d2a_offset_m: 3  # [m] authors: d2a = exp(-scale clip(dist - offset, 0, clip)^2)
    d2a_clip_m: 20  # [m] authors: upper clip of d2a's distance
    d2a_scale: 0.3  # [1/m^2] authors: d2a's exponent scale
    comfort_scale: 10  # authors: jerk and lateral acceleration are divided by this
    lane_change_distance_m: 3.2  # [m] target feature: lateral metres per lane change still needed
    unreachable_goal_m: 50  # [m] target feature of a path from which the goal cannot be reached
    proximity_radius_m: 6  # [m] distance to agents: agents farther than this cost 0
    ttc_threshold_s: 3  # [s] times to collision below this cost (threshold - ttc)
    agent_length_m: 5  # [m] predicted agents are boxes of this size
    agent_width_m: 2  # [m] predicted agents' box width
    collision_margin_m: 0.2  # [m] added to the ego's box in the collision feature
  path_lanes: road  # lanes with candidate paths: road (every lane of the ego's road, as SMARTS's waypoint paths) or neighbours
  exploration_epsilon: 0  # probability that a planning cycle ignores the safety terms
replan_every: 5  # [steps] executed steps per plan (the paper: 5 testing, 15 training)
