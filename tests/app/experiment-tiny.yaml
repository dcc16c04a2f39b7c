# A tiny experiment for the tests (tests/app/experiment.sh): two training seeds of ours (3
# episodes, a few gradient steps) and of PPO (300 simulator steps), CVTR, 2 test flows.
scenarios: [scenarios/intersection.yaml, scenarios/overtake.yaml]
test_seeds: "0-1"
training_seeds: [1, 2]
train_episodes: 3
rl_budget_steps: 300
bench_shards: 2
bench_workers: 1
cvtr: true
ours: {config: tests/app/experiment-train.yaml}
no_interaction: {enabled: false}
no_exploration: {enabled: false}
ppo: {config: tests/app/experiment-rl.yaml}
sac: {enabled: false}
td3: {enabled: false}
