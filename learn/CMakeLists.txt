# Online learning (paper Section III-C, Algorithm 1): replay buffer, trainer, the training loop.
# LibTorch appears in this folder's sources (trainer.cpp) and in predictor/, nowhere else.
find_package(Torch REQUIRED)
add_library(interplay_learn src/online.cpp src/replay_buffer.cpp src/trainer.cpp)
target_include_directories(interplay_learn PUBLIC include)
target_link_libraries(interplay_learn PUBLIC interplay_planner interplay_predictor PRIVATE ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json interplay_warnings)
