# The app's commands live in a library so tests exercise them without spawning the binary.
add_library(interplay_app STATIC src/bench.cpp src/episodes.cpp src/follow.cpp src/perf.cpp src/render.cpp src/summary.cpp)
target_include_directories(interplay_app PUBLIC src)
target_link_libraries(interplay_app
  PUBLIC interplay_learn interplay_planner interplay_predictor interplay_sim nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::CAIRO Threads::Threads interplay_warnings)

add_executable(interplay src/main.cpp)
target_link_libraries(interplay PRIVATE interplay_app CLI11::CLI11 interplay_warnings)
target_compile_definitions(interplay PRIVATE INTERPLAY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
