# merged training configuration of this run
scenarios:
  - scenarios/intersection.yaml
  - scenarios/merge.yaml
  - scenarios/overtake.yaml
episodes: 1000
min_buffer_episodes: 20
steps_per_episode: 50
batch: 32
epsilon_start: 1
epsilon_end: 0.05
epsilon_decay_episodes: 475
exploration: true
use_interaction: true
replan_every: 15
seed: 1
checkpoint_every: 50
threads: 2
optim:
  learning_rate: 0.0002
  decay: 0.8
  decay_every_steps: 5000
  grad_clip_norm: 5
