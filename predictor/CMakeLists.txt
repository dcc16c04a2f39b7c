# Predictors (paper Section III-B): CVTR and the LibTorch interaction-aware model. LibTorch is
# found here only; no public header of this folder includes it.
find_package(Torch REQUIRED)
add_library(interplay_predictor src/cvtr.cpp src/model.cpp src/neural.cpp)
target_include_directories(interplay_predictor PUBLIC include PRIVATE src)
target_link_libraries(interplay_predictor PUBLIC interplay_sim PRIVATE ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json interplay_warnings)
