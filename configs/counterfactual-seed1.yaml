# Issue 33's comparison (docs/counterfactual.md): ours trained with the paper's protocol against ours
# trained with counterfactual data (one candidate the ego did not execute per planning cycle, rolled
# out in a fork of the world and stored as training samples), on today's default world and the same
# training seed, benched on seeds 0-199 beside CVTR and the oracle (privileged: true futures).
#   interplay experiment configs/counterfactual-seed1.yaml -o runs/counterfactual-seed1 --jobs 2
# Two one-thread trainings side by side on 2 cores: 12-14 s per episode each (the paper's protocol),
# about 4 h. Running it again continues where it stopped; Ctrl-C checkpoints both.
scenarios: [scenarios/intersection.yaml, scenarios/merge.yaml, scenarios/overtake.yaml]
test_seeds: "0-199"
training_seeds: [1]
train_episodes: 1000
cvtr: true
oracle: true
counterfactual_branches: 1
ours: {enabled: true, config: configs/train-1thread.yaml}
counterfactual: {enabled: true, config: configs/train-1thread.yaml}
no_interaction: {enabled: false}
no_exploration: {enabled: false}
ppo: {enabled: false}
sac: {enabled: false}
td3: {enabled: false}
