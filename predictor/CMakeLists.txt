# CVTR and the LibTorch interaction-aware predictor (paper Section III-B). Sources arrive with the
# predictor issues; LibTorch is found here only, never in sim/ or planner/.
add_library(interplay_predictor INTERFACE)
target_link_libraries(interplay_predictor INTERFACE interplay_sim)
