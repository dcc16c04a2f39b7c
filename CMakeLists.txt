cmake_minimum_required(VERSION 3.22)
project(interplay VERSION 0.1.0 LANGUAGES CXX)

# Release unless the user asks otherwise: users benchmark, and debug builds are 10x slower.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

find_program(INTERPLAY_CCACHE ccache)
if(INTERPLAY_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${INTERPLAY_CCACHE})
endif()

# Warnings for our own targets only (third-party headers are SYSTEM includes).
add_library(interplay_warnings INTERFACE)
target_compile_options(interplay_warnings INTERFACE -Wall -Wextra -Wpedantic)

find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)

add_subdirectory(sim)
add_subdirectory(planner)
add_subdirectory(predictor)
add_subdirectory(learn)
add_subdirectory(app)

include(CTest)
if(BUILD_TESTING)
  find_package(doctest REQUIRED)
  add_subdirectory(tests)
endif()
