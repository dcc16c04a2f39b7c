# Online learning (paper Section III-C, Algorithm 1). interplay_learn holds what needs no LibTorch
# (replay buffer, configuration); libinterplay_neural.so holds the trainer, the training loop,
# the benchmarks and the predictor's LibTorch part, behind one table (neural_api.hpp).
add_library(interplay_learn STATIC src/driving_env.cpp src/replay_buffer.cpp src/rl_train_config.cpp src/run_state.cpp src/train_config.cpp)
target_include_directories(interplay_learn PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(interplay_learn PUBLIC interplay_planner interplay_predictor PRIVATE nlohmann_json::nlohmann_json interplay_warnings)

if(NOT INTERPLAY_NEURAL)
  return()
endif()
find_package(Torch REQUIRED)
find_package(OpenMP REQUIRED)  # ATen's parallel_for is a header template over `omp parallel`
add_library(interplay_neural SHARED src/benchmark.cpp src/neural_api.cpp src/online.cpp src/rl.cpp src/rl_extractor.cpp src/rl_train.cpp src/trainer.cpp
  $<TARGET_OBJECTS:interplay_predictor_torch>)
# The plugin is the torch side: its learn/ sources see the predictor's private LibTorch module.
target_include_directories(interplay_neural PUBLIC include ${PROJECT_SOURCE_DIR}/predictor/include
  PRIVATE ${PROJECT_SOURCE_DIR}/predictor/src)
target_link_libraries(interplay_neural PUBLIC interplay_learn PRIVATE ${TORCH_LIBRARIES} OpenMP::OpenMP_CXX
  nlohmann_json::nlohmann_json interplay_warnings)
# <bin>/../lib/interplay/ in the build tree as in an install: where the binary looks for it.
set_target_properties(interplay_neural PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib/interplay)
