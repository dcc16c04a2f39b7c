# The app's commands live in a library so tests exercise them without spawning the binary.
add_library(interplay_app STATIC src/eval/bench.cpp src/core/log.cpp src/eval/experiment.cpp src/view/fig6.cpp src/view/plot.cpp src/view/replay.cpp src/traffic/calibrate.cpp src/commands/calibrate.cpp src/eval/evaluate.cpp src/commands/evaluate.cpp src/core/episodes.cpp src/traffic/follow.cpp src/core/neural_plugin.cpp src/core/output.cpp src/core/paths.cpp src/eval/perf.cpp src/core/process.cpp src/traffic/traci.cpp src/traffic/sumo_world.cpp src/core/stop.cpp src/traffic/traffic_sets.cpp
  src/view/render.cpp src/eval/stats.cpp src/eval/intervals.cpp src/eval/summary.cpp src/eval/training_runs.cpp src/eval/ship.cpp src/core/folder_lock.cpp
  src/commands/bench.cpp src/commands/check_parity.cpp src/commands/experiment.cpp src/commands/config.cpp src/commands/export_sumo.cpp src/commands/import_sumo.cpp src/commands/follow.cpp src/commands/perf.cpp
  src/commands/run.cpp src/commands/train.cpp src/commands/train_rl.cpp src/commands/validate.cpp)
target_include_directories(interplay_app PUBLIC src)
# The sources' commit, for --version and the training logs: regenerated at every build (a cheap
# git call), rewritten only when it changes.
set(INTERPLAY_COMMIT_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/build_commit.cpp)
add_custom_target(interplay_commit
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${INTERPLAY_COMMIT_CPP} -P ${PROJECT_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${INTERPLAY_COMMIT_CPP}
  COMMENT "" VERBATIM)
target_sources(interplay_app PRIVATE ${INTERPLAY_COMMIT_CPP} src/core/version.cpp)
set_source_files_properties(src/core/version.cpp PROPERTIES COMPILE_DEFINITIONS INTERPLAY_VERSION="${PROJECT_VERSION}")
add_dependencies(interplay_app interplay_commit)
target_link_libraries(interplay_app
  PUBLIC interplay_learn interplay_planner interplay_predictor interplay_sim nlohmann_json::nlohmann_json CLI11::CLI11
  PRIVATE PkgConfig::CAIRO Threads::Threads spdlog::spdlog ${CMAKE_DL_LIBS} interplay_warnings)

add_executable(interplay src/main.cpp)
target_link_libraries(interplay PRIVATE interplay_app CLI11::CLI11 interplay_warnings)
if(INTERPLAY_NEURAL)
  add_dependencies(interplay interplay_neural)  # loaded at run time, not linked
endif()

