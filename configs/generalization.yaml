# Generalization: the models and policies trained on the paper's three scenarios, tested on the five
# they never saw (docs/scenarios.md), beside CVTR and the rule-based ego; nothing is trained:
#   interplay experiment configs/generalization.yaml -o runs/generalization
# One table, table_generalization (every row), plus Tables 1 and 2's layout for these scenarios.
# The traffic is each scenario's own (today's calibrated defaults). The shipped models and policies
# were trained in the traffic before the calibration (models/README.md); the retrain replaces them.
scenarios: [scenarios/roundabout.yaml, scenarios/left_turn_across.yaml, scenarios/on_ramp.yaml, scenarios/lane_drop.yaml,
            scenarios/curved_highway.yaml]
test_seeds: "0-49"
cvtr: true
rule: true
ours: {fixed: models/interplay.ipred}
no_interaction: {fixed: models/ablations/no_interaction.ipred}
no_exploration: {fixed: models/ablations/no_exploration.ipred}
ppo: {fixed: models/rl/ppo.policy.pt}
sac: {fixed: models/rl/sac.policy.pt}
td3: {fixed: models/rl/td3.policy.pt}
