add_library(interplay_sim
  src/lane_graph.cpp
  src/lane_graph_builder.cpp
  src/polyline.cpp
  src/scenario_loader.cpp
  src/spatial_index.cpp
  src/yaml_reader.cpp)
target_include_directories(interplay_sim PUBLIC include PRIVATE src)
target_link_libraries(interplay_sim PRIVATE yaml-cpp interplay_warnings)
