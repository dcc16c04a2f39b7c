find_package(box2d REQUIRED)
add_library(interplay_sim
  src/files.cpp
  src/benchmark.cpp
  src/collision.cpp
  src/config.cpp
  src/ego_driver.cpp
  src/ego_model.cpp
  src/episode.cpp
  src/counterfactual.cpp
  src/fcd.cpp
  src/observation.cpp
  src/polynomial.cpp
  src/reference_path.cpp
  src/idm.cpp
  src/junction.cpp
  src/lane_change.cpp
  src/world.cpp
  src/world_ego.cpp
  src/world_external.cpp
  src/world_following.cpp
  src/world_insertion.cpp
  src/world_junction.cpp
  src/world_lane_change.cpp
  src/world_lanes.cpp
  src/world_routing.cpp
  src/lane_graph.cpp
  src/lane_graph_builder.cpp
  src/polyline.cpp
  src/scenario_loader.cpp
  src/spatial_index.cpp
  src/sumo_export.cpp
  src/sumo_import.cpp
  src/xml_reader.cpp
  src/yaml_reader.cpp)
target_include_directories(interplay_sim PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE src)
# yaml-cpp and Box2D are behind our own types: no public header includes them.
target_link_libraries(interplay_sim PRIVATE yaml-cpp box2d::box2d $<BUILD_INTERFACE:interplay_warnings>)
# interplay::sim for other projects (the installed CMake package) and inside this one alike.
set_target_properties(interplay_sim PROPERTIES EXPORT_NAME sim)
add_library(interplay::sim ALIAS interplay_sim)
