# Frenet sampling planner (paper Section III-A): candidates, the seven-feature cost, the choice.
add_library(interplay_planner src/candidates.cpp src/cost.cpp src/planner.cpp src/closed_loop.cpp)
target_include_directories(interplay_planner PUBLIC include)
target_link_libraries(interplay_planner PUBLIC interplay_sim PRIVATE interplay_warnings)
