# The paper's protocol (configs/paper.yaml) with one training seed: what models/ ships (issue 14).
#   interplay experiment configs/paper-seed1.yaml -o runs/paper-seed1 --jobs 3
# (On 2 cores a one-thread training uses its core best: 12-13 s per episode with two side by side,
# against 9.4 s for the earlier shipped model's run alone on both; a third job keeps both cores busy when
# the first two end, at 22 s per episode each while three share the two cores.)
# Ours and the two ablations: 1000 episodes each, 50 gradient steps per episode, batch 32,
# epsilon 1 -> 0.05 (configs/train.yaml's defaults), one torch thread each (configs/train-1thread.yaml).
# PPO: train-rl's defaults. SAC and TD3: the d = 64 extractor (configs/rl-{sac,td3}-d64.yaml).
# Every RL run: train-rl's default budget, the simulator steps of 1000 training episodes.
# On the 2-core machine a neural training took 2 h 45 min alone on both cores (the earlier model);
# a SAC or TD3 run 2.5-2.7 h on an idle core (estimated), PPO 7 min. Running it again continues
# where it stopped; Ctrl-C stops it with every training checkpointed.
scenarios: [scenarios/intersection.yaml, scenarios/merge.yaml, scenarios/overtake.yaml]
test_seeds: "0-49"
training_seeds: [1]
train_episodes: 1000
rl_budget_steps: 0
cvtr: true
ours: {enabled: true, config: configs/train-1thread.yaml}
no_interaction: {enabled: true, config: configs/train-1thread.yaml}
no_exploration: {enabled: true, config: configs/train-1thread.yaml}
ppo: {enabled: true}
sac: {enabled: true, config: configs/rl-sac-d64.yaml}
td3: {enabled: true, config: configs/rl-td3-d64.yaml}
