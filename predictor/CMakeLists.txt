# Predictors (paper Section III-B). interplay_predictor is CVTR and the interface (no LibTorch);
# the LibTorch model, its kernels, parity and benchmarks are an object library that goes into
# libinterplay_neural (learn/), the shared library the binary loads only when a command needs it.
# weights_format (the checked layout of weight files) is here too, so the fuzzers read it without LibTorch.
add_library(interplay_predictor STATIC src/cvtr.cpp src/oracle.cpp src/kernel_set.cpp src/weights_format.cpp)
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
  src/fused_layers.cpp src/kernels.cpp src/kernels_avx512.cpp src/kernels_avx2.cpp src/kernels_scalar.cpp src/model.cpp
  src/neural.cpp src/threads.cpp)
# The kernel sets: each file is built for its instruction set alone and runs only where the CPU
# reports it (kernels.cpp decides). All three compute the same bits (kernels_generic.hpp).
# (GCC 12 warns falsely inside its own AVX-512 intrinsics headers.)
set_source_files_properties(src/kernels_avx512.cpp PROPERTIES COMPILE_OPTIONS
  "-mavx512f;-mavx512vl;-mavx512dq;-mavx512bw;-mfma;-O3;-Wno-maybe-uninitialized")
set_source_files_properties(src/kernels_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma;-O3")
set_source_files_properties(src/kernels_scalar.cpp PROPERTIES COMPILE_OPTIONS "-O3")
target_include_directories(interplay_predictor_torch PUBLIC include PRIVATE src)
target_link_libraries(interplay_predictor_torch PUBLIC interplay_predictor PRIVATE ${TORCH_LIBRARIES} OpenMP::OpenMP_CXX
  nlohmann_json::nlohmann_json interplay_warnings)
