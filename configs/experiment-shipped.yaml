# Tables 1 and 2 from what is shipped, nothing trained (minutes on 2 cores):
#   interplay experiment configs/experiment-shipped.yaml -o runs/shipped
# Only the methods with a shipped model or policy are on.
scenarios: [scenarios/intersection.yaml, scenarios/merge.yaml, scenarios/overtake.yaml]
test_seeds: "0-49"
cvtr: true
ours: {fixed: models/interplay.ipred}
no_interaction: {enabled: false}
no_exploration: {enabled: false}
ppo: {fixed: models/rl/ppo.policy.pt}
sac: {fixed: models/rl/sac.policy.pt}
td3: {fixed: models/rl/td3.policy.pt}
