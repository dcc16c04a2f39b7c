# Online learning (paper Algorithm 1), replay buffer, RL baselines. Sources arrive with the learning issue.
add_library(interplay_learn INTERFACE)
target_link_libraries(interplay_learn INTERFACE interplay_planner interplay_predictor)
