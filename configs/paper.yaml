# The paper's evaluation (Huang et al. 2023, Tables 1 and 2, Figure 5):
#   interplay experiment configs/paper.yaml -o runs/paper
# Every method trained with five seeds, tested on 50 flows per scenario. This is days of CPU on a
# laptop: --slurm runs it as job arrays on a cluster; `fixed:` reuses a trained model or policy.
# `interplay config experiment` lists every key.
scenarios: [scenarios/intersection.yaml, scenarios/merge.yaml, scenarios/overtake.yaml]
test_seeds: "0-49"
training_seeds: [1, 2, 3, 4, 5]
train_episodes: 1000
rl_budget_steps: 0          # train-rl's default: the simulator steps of 1000 training episodes
bench_shards: 1
cvtr: true
ours: {enabled: true, config: configs/train.yaml}
no_interaction: {enabled: true, config: configs/train.yaml}
no_exploration: {enabled: true, config: configs/train.yaml}
ppo: {enabled: true}
sac: {enabled: true}
td3: {enabled: true}
