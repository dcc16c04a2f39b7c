# merged configuration of this RL training run (interplay config train-rl lists every key)
algo: sac  # the algorithm
scenarios: ["scenarios/intersection.yaml", "scenarios/merge.yaml", "scenarios/overtake.yaml"]  # scenario files; episode k runs scenario k mod n
seed: 2  # run seed: traffic (the flows of `interplay train` with this seed), weights, actions
budget_steps: 122108  # [steps] simulator steps of training (default: the 1000 training episodes in models/rl/budget.planner_log.csv); the last episode is finished
checkpoint_every: 50  # episodes between checkpoints
threads: 1  # torch intra-op threads (a run is reproducible for a thread count)
env:  # the driving environment: action mapping, decision rate, reward cost, traffic
  decision_steps: 5  # [steps] executed steps per action (5 = 2 Hz, the planner's test-time rate)
  max_speed_mps: 16  # [m/s] target speed of a0 = +1 (a0 = -1: 0 m/s)
  lane_threshold: 0.3333333333333333  # a1 below -this: the path to the right; above +this: to the left
  planner:  # the trajectory generator and the reward's cost (weights and feature definitions)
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
  world:  # traffic stepping
    scheme: ballistic  # IDM update: ballistic (stops inside a step), semi-implicit Euler, or ballistic_clamped (SUMO's IDM: the speed clamped at 0, the step's distance (v + v') dt / 2)
    ego_lane: front  # the ego's lane as traffic sees it: front (its front bumper's, as traffic cars'; the default) or centre (under its centre: the world before the retrain)
    lookahead_m: 150  # [m] leaders are searched this far along the route
    junction_range_m: 80  # [m] foes approaching a conflict are considered this far out
    collisions: true  # run the collision checks every step
  execution:  # how the ego follows the trajectory
    mode: bicycle  # bicycle: kinematic bicycle with pure pursuit; target-pose: SMARTS's exact next pose
    wheelbase_m: 2.5  # [m] bicycle: axle distance
    max_accel_mps2: 4  # [m/s^2] bicycle: actuator limit
    max_decel_mps2: 9  # [m/s^2] bicycle: actuator limit
    max_steer_rad: 0.6  # [rad] bicycle: front wheel angle limit
    max_steer_rate_rps: 1.2  # [rad/s] bicycle: steering rate limit
    max_step_m: 2.8  # [m] target-pose: move cap per step (28 m/s at 0.1 s)
ppo:  # PPO (used when algo = ppo)
  hidden: [64, 64]  # policy and value MLP widths (tanh)
  learning_rate: 3e-04  # Adam (eps 1e-5)
  n_steps: 2048  # rollout length per update
  batch_size: 64  # minibatch
  n_epochs: 10  # passes over each rollout
  gamma: 0.99  # discount
  gae_lambda: 0.95  # GAE lambda
  clip_range: 0.2  # clipped objective: ratio in 1 +- this
  ent_coef: 0  # entropy bonus
  vf_coef: 0.5  # value loss weight
  max_grad_norm: 0.5  # gradient norm clip
  normalize_advantage: true  # per-minibatch advantage normalisation
  log_std_init: 0  # Box actions: initial state-independent log sigma
  extractor:  # the feature extractor (shared by policy and value)
    kind: attention  # flat: the observation as is; attention: the predictor's encoders (driving observations)
    d_model: 128  # attention: feature width (the paper's 128; 64 saves CPU)
    heads: 8  # attention: heads (d_model must divide by it)
    ffn: 512  # attention: feed-forward width of each block
    hidden: 64  # attention: the state and waypoint MLPs' hidden width
sac:  # SAC (used when algo = sac)
  hidden: [256, 256]  # actor and critic MLP widths (ReLU)
  learning_rate: 3e-04  # Adam: actor, critics, entropy coefficient
  buffer_size: 1000000  # replay capacity (transitions)
  batch_size: 256  # minibatch
  gamma: 0.99  # discount
  tau: 0.005  # Polyak factor of the target critics
  learning_starts: 100  # uniform random actions before this many steps
  train_freq: 1  # environment steps between updates
  gradient_steps: 1  # updates each time
  init_entropy_coef: 1  # automatic temperature: alpha starts here
  target_entropy: 0  # 0: -dim(A)
  extractor:  # the feature extractor (actor and critic have one each)
    kind: attention  # flat: the observation as is; attention: the predictor's encoders (driving observations)
    d_model: 64  # attention: feature width (the paper's 128; 64 saves CPU)
    heads: 4  # attention: heads (d_model must divide by it)
    ffn: 256  # attention: feed-forward width of each block
    hidden: 64  # attention: the state and waypoint MLPs' hidden width
td3:  # TD3 (used when algo = td3)
  hidden: [400, 300]  # actor and critic MLP widths (ReLU)
  learning_rate: 0.001  # Adam: actor and critics
  buffer_size: 1000000  # replay capacity (transitions)
  batch_size: 256  # minibatch (SB3 >= 2.3: 256)
  gamma: 0.99  # discount
  tau: 0.005  # Polyak factor of the targets
  learning_starts: 100  # uniform random actions before this many steps
  train_freq: 1  # environment steps between updates
  gradient_steps: 1  # critic updates each time
  policy_delay: 2  # actor and targets updated every this many critic updates
  target_policy_noise: 0.2  # target policy smoothing: N(0, this) on the target action
  target_noise_clip: 0.5  # ... clipped to +-this
  exploration_noise: 0.1  # N(0, this) on the actor's action while collecting (0: SB3's default, none)
  extractor:  # the feature extractor (actor and critic have one each, with targets)
    kind: attention  # flat: the observation as is; attention: the predictor's encoders (driving observations)
    d_model: 128  # attention: feature width (the paper's 128; 64 saves CPU)
    heads: 8  # attention: heads (d_model must divide by it)
    ffn: 512  # attention: feed-forward width of each block
    hidden: 64  # attention: the state and waypoint MLPs' hidden width
