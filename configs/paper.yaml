# The paper's evaluation (Huang et al. 2023, Tables 1 and 2, Figure 5), as the retrain runs it:
#   interplay experiment configs/paper.yaml -o runs/paper --jobs 2
# Every method trained with five seeds on today's default world, tested on the paper's 50 flows per
# scenario (seeds 0-49) and on 200 more (seeds 50-249, tables *_seeds50-249) for tighter intervals;
# CVTR, w/o interaction and ours also in the SUMO world (table_worlds). One torch thread per
# training, two side by side on 2 cores (1.5-1.8 h each there for the neural runs of seed 1); --slurm runs it as job arrays on a
# cluster; `fixed:` reuses a trained model or policy. `interplay config experiment` lists every key.
# SAC and TD3 use the d = 64 extractor (configs/rl-{sac,td3}-d64.yaml, docs/rl.md).
scenarios: [scenarios/intersection.yaml, scenarios/merge.yaml, scenarios/overtake.yaml]
test_seeds: "0-49"
extra_test_seeds: "50-249"
training_seeds: [1, 2, 3, 4, 5]
train_episodes: 1000
rl_budget_steps: 0          # train-rl's default: the simulator steps of 1000 training episodes
bench_shards: 1
cvtr: true
cvtr_also_sumo: true
ours: {enabled: true, config: configs/train-1thread.yaml, also_sumo: true}
no_interaction: {enabled: true, config: configs/train-1thread.yaml, also_sumo: true}
no_exploration: {enabled: true, config: configs/train-1thread.yaml}
ppo: {enabled: true}
sac: {enabled: true, config: configs/rl-sac-d64.yaml}
td3: {enabled: true, config: configs/rl-td3-d64.yaml}
