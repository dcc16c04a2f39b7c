# Tables 1 and 2 from what is shipped, nothing trained (minutes on 2 cores):
#   interplay experiment configs/experiment-shipped.yaml -o runs/shipped
# Every shipped model and policy: ours and both ablations (models/), the RL baselines (models/rl/).
scenarios: [scenarios/intersection.yaml, scenarios/merge.yaml, scenarios/overtake.yaml]
test_seeds: "0-49"
cvtr: true
ours: {fixed: models/interplay.ipred}
no_interaction: {fixed: models/ablations/no_interaction.ipred}
no_exploration: {fixed: models/ablations/no_exploration.ipred}
ppo: {fixed: models/rl/ppo.policy.pt}
sac: {fixed: models/rl/sac.policy.pt}
td3: {fixed: models/rl/td3.policy.pt}
