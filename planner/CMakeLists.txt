# Frenet sampling planner (paper Section III-A). Sources arrive with the planner issue; the target
# exists now so the dependency graph app -> learn -> planner -> sim is fixed from the start.
add_library(interplay_planner INTERFACE)
target_link_libraries(interplay_planner INTERFACE interplay_sim)
