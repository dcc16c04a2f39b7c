find_package(box2d REQUIRED)
add_library(interplay_sim
  src/collision.cpp
  src/config.cpp
  src/ego_driver.cpp
  src/ego_model.cpp
  src/episode.cpp
  src/observation.cpp
  src/polynomial.cpp
  src/reference_path.cpp
  src/idm.cpp
  src/world.cpp
  src/lane_graph.cpp
  src/lane_graph_builder.cpp
  src/polyline.cpp
  src/scenario_loader.cpp
  src/spatial_index.cpp
  src/yaml_reader.cpp)
target_include_directories(interplay_sim PUBLIC include PRIVATE src)
target_link_libraries(interplay_sim PUBLIC yaml-cpp PRIVATE box2d::box2d interplay_warnings)
