# Online learning (paper Section III-C, Algorithm 1): replay buffer, trainer, the training loop.
# LibTorch appears in this folder's sources (trainer.cpp) and in predictor/, nowhere else.
find_package(Torch REQUIRED)
find_package(OpenMP REQUIRED)  # ATen's parallel_for is a header template over `omp parallel`
add_library(interplay_learn src/benchmark.cpp src/online.cpp src/replay_buffer.cpp src/trainer.cpp)
target_include_directories(interplay_learn PUBLIC include)
target_link_libraries(interplay_learn PUBLIC interplay_planner interplay_predictor PRIVATE ${TORCH_LIBRARIES} OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json interplay_warnings)
