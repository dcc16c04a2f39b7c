# Predictors (paper Section III-B): CVTR here; the LibTorch interaction-aware model arrives with
# its issue. LibTorch will be found in this folder only, never in sim/ or planner/.
add_library(interplay_predictor src/cvtr.cpp)
target_include_directories(interplay_predictor PUBLIC include)
target_link_libraries(interplay_predictor PUBLIC interplay_sim PRIVATE interplay_warnings)
