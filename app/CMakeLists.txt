# The app's commands live in a library so tests exercise them without spawning the binary.
add_library(interplay_app STATIC src/bench.cpp src/log.cpp src/experiment.cpp src/fig6.cpp src/plot.cpp src/replay.cpp src/calibrate.cpp src/commands/calibrate.cpp src/evaluate.cpp src/commands/evaluate.cpp src/episodes.cpp src/follow.cpp src/neural_plugin.cpp src/output.cpp src/paths.cpp src/perf.cpp src/process.cpp src/traci.cpp src/sumo_world.cpp src/stop.cpp src/traffic_sets.cpp
  src/render.cpp src/stats.cpp src/summary.cpp src/training_runs.cpp src/folder_lock.cpp
  src/commands/bench.cpp src/commands/check_parity.cpp src/commands/experiment.cpp src/commands/config.cpp src/commands/export_sumo.cpp src/commands/follow.cpp src/commands/perf.cpp
  src/commands/run.cpp src/commands/train.cpp src/commands/train_rl.cpp src/commands/validate.cpp)
target_include_directories(interplay_app PUBLIC src)
# The sources' commit, for --version and the training logs: regenerated at every build (a cheap
# git call), rewritten only when it changes.
set(INTERPLAY_COMMIT_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/build_commit.cpp)
add_custom_target(interplay_commit
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${INTERPLAY_COMMIT_CPP} -P ${PROJECT_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${INTERPLAY_COMMIT_CPP}
  COMMENT "" VERBATIM)
target_sources(interplay_app PRIVATE ${INTERPLAY_COMMIT_CPP} src/version.cpp)
set_source_files_properties(src/version.cpp PROPERTIES COMPILE_DEFINITIONS INTERPLAY_VERSION="${PROJECT_VERSION}")
add_dependencies(interplay_app interplay_commit)
target_link_libraries(interplay_app
  PUBLIC interplay_learn interplay_planner interplay_predictor interplay_sim nlohmann_json::nlohmann_json CLI11::CLI11
  PRIVATE PkgConfig::CAIRO Threads::Threads spdlog::spdlog ${CMAKE_DL_LIBS} interplay_warnings)

add_executable(interplay src/main.cpp)
target_link_libraries(interplay PRIVATE interplay_app CLI11::CLI11 interplay_warnings)
if(INTERPLAY_NEURAL)
  add_dependencies(interplay interplay_neural)  # loaded at run time, not linked
endif()

