# Frenet sampling planner (paper Section III-A): candidates, the seven-feature cost, the choice.
add_library(interplay_planner src/candidates.cpp src/cost.cpp src/planner.cpp src/closed_loop.cpp src/episode_runner.cpp)
target_include_directories(interplay_planner PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(interplay_planner PUBLIC interplay_sim PRIVATE Threads::Threads $<BUILD_INTERFACE:interplay_warnings>)
set_target_properties(interplay_planner PROPERTIES EXPORT_NAME planner)
add_library(interplay::planner ALIAS interplay_planner)
