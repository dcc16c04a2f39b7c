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
# The static libraries also go into libinterplay_neural.so.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

# The LibTorch side (neural predictor, training) can be left out: the sanitizer build
# (scripts/sanitize) checks the simulator, planner, parsers and commands without it.
option(INTERPLAY_NEURAL "build libinterplay_neural.so (LibTorch)" ON)
# AddressSanitizer + UndefinedBehaviorSanitizer on every target (scripts/sanitize).
option(INTERPLAY_SANITIZE "build with -fsanitize=address,undefined" OFF)
if(INTERPLAY_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# The libFuzzer targets in fuzz/ (clang). Every library is then compiled with libFuzzer's coverage
# instrumentation, so that the fuzzers are guided by the parsers' branches, not only their harness's;
# the tests of such a build run as usual (the sanitizer runtime has the coverage hooks).
option(INTERPLAY_FUZZ "build the libFuzzer targets in fuzz/ (clang)" OFF)
if(INTERPLAY_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# One numerics on every CPU: no contraction of a * b + c into an FMA behind the code's back (GCC's
# default outside ISO mode, and on wherever -march enables FMA). The kernels fuse explicitly, in the
# same places on every instruction set; nothing is built with fast-math.
add_compile_options(-ffp-contract=off -fno-fast-math)

find_program(INTERPLAY_CCACHE ccache)
if(INTERPLAY_CCACHE)
  # CCACHE_BASEDIR: paths under the source tree are hashed relative to it, so that another clone or
  # worktree of the same sources (a fresh-clone check, scripts/retrain's pinned build) hits the cache.
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${PROJECT_SOURCE_DIR} ${INTERPLAY_CCACHE})
endif()

# Warnings for our own targets only (third-party headers are SYSTEM includes).
add_library(interplay_warnings INTERFACE)
target_compile_options(interplay_warnings INTERFACE -Wall -Wextra -Wpedantic)

find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(spdlog REQUIRED)  # the app's diagnostics (app/src/core/log.cpp); the libraries never log
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)

add_subdirectory(sim)
add_subdirectory(planner)
add_subdirectory(predictor)
add_subdirectory(learn)
add_subdirectory(app)
if(INTERPLAY_FUZZ)
  add_subdirectory(fuzz)
endif()

# ---------------------------------------------------------------- install
# <prefix>/bin/interplay, <prefix>/lib/interplay/libinterplay_neural.so (loaded by the binary
# relative to itself), <prefix>/share/interplay/{scenarios,configs,models} (found relative to the
# binary or through INTERPLAY_DATA), and the CMake package interplay (interplay::sim, ::planner).
# The build tree has the same layout: share/interplay links to the sources' data.
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/share/interplay)
foreach(dir scenarios configs models)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${dir} ${CMAKE_BINARY_DIR}/share/interplay/${dir} SYMBOLIC)
endforeach()
install(DIRECTORY scenarios configs models DESTINATION share/interplay)
install(TARGETS interplay RUNTIME DESTINATION bin)
if(INTERPLAY_NEURAL)
  install(TARGETS interplay_neural LIBRARY DESTINATION lib/interplay)
endif()
install(TARGETS interplay_sim interplay_planner EXPORT interplayTargets ARCHIVE DESTINATION lib)
install(DIRECTORY sim/include/ planner/include/ DESTINATION include)
install(EXPORT interplayTargets NAMESPACE interplay:: DESTINATION lib/cmake/interplay)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/interplayConfig.cmake.in ${CMAKE_BINARY_DIR}/interplayConfig.cmake
  INSTALL_DESTINATION lib/cmake/interplay)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/interplayConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/interplayConfig.cmake ${CMAKE_BINARY_DIR}/interplayConfigVersion.cmake
  DESTINATION lib/cmake/interplay)

include(CTest)
if(BUILD_TESTING)
  find_package(doctest REQUIRED)
  add_subdirectory(tests)
endif()
