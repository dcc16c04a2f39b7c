# Predictors (paper Section III-B). interplay_predictor is CVTR and the interface (no LibTorch);
# the LibTorch model, its kernels, parity and benchmarks are an object library that goes into
# libinterplay_neural (learn/), the shared library the binary loads only when a command needs it.
# weights_format (the checked layout of weight files) is here too, so the fuzzers read it without LibTorch.
add_library(interplay_predictor STATIC src/cvtr.cpp src/weights_format.cpp)
target_include_directories(interplay_predictor PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(interplay_predictor PUBLIC interplay_sim PRIVATE nlohmann_json::nlohmann_json interplay_warnings)

if(NOT INTERPLAY_NEURAL)
  return()
endif()
find_package(Torch REQUIRED)
# ATen's parallel_for is a header template over `omp parallel`: our sources need OpenMP to split
# work among LibTorch's intra-op threads (the same libgomp LibTorch uses).
find_package(OpenMP REQUIRED)
add_library(interplay_predictor_torch OBJECT src/benchmark.cpp src/fused_attention.cpp src/fused_decoder.cpp
  src/fused_layers.cpp src/kernels.cpp src/kernels_avx512.cpp src/model.cpp src/neural.cpp)
# Only this file is built for AVX-512; it runs only where the CPU reports it (kernels.cpp decides).
set_source_files_properties(src/kernels_avx512.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx512vl;-mavx512dq;-mfma;-O3;-Wno-maybe-uninitialized")
# (GCC 12 warns falsely inside its own AVX-512 intrinsics headers.)
target_include_directories(interplay_predictor_torch PUBLIC include PRIVATE src)
target_link_libraries(interplay_predictor_torch PUBLIC interplay_predictor PRIVATE ${TORCH_LIBRARIES} OpenMP::OpenMP_CXX
  nlohmann_json::nlohmann_json interplay_warnings)
