# The paper's online-learning protocol (Algorithm 1). Every key is optional; these are the defaults.
scenarios: [scenarios/intersection.yaml, scenarios/merge.yaml, scenarios/overtake.yaml]
episodes: 1000
min_buffer_episodes: 20      # no gradient step before this many episodes are stored
steps_per_episode: 50        # gradient steps after each episode
batch: 32
epsilon_start: 1.0           # probability that a planning cycle ignores the safety cost
epsilon_end: 0.05
epsilon_decay_episodes: 475
exploration: true            # false: the "w/o exploration" ablation
use_interaction: true        # false: the "w/o interaction" ablation
replan_every: 15             # executed steps per plan while training
seed: 1
checkpoint_every: 50
threads: 0                   # torch threads for gradient steps; 0 = every core (planning uses 1)
optim:
  learning_rate: 2.0e-4
  decay: 0.8
  decay_every_steps: 5000
  grad_clip_norm: 5.0
