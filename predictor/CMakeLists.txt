# Predictors (paper Section III-B): CVTR and the LibTorch interaction-aware model. LibTorch is
# found here only; no public header of this folder includes it.
find_package(Torch REQUIRED)
# ATen's parallel_for is a header template over `omp parallel`: our sources need OpenMP to split
# work among LibTorch's intra-op threads (the same libgomp LibTorch uses).
find_package(OpenMP REQUIRED)
add_library(interplay_predictor src/benchmark.cpp src/cvtr.cpp src/fused_attention.cpp src/fused_decoder.cpp src/fused_layers.cpp src/kernels.cpp
  src/kernels_avx512.cpp src/model.cpp src/neural.cpp)
# Only this file is built for AVX-512; it runs only where the CPU reports it (kernels.cpp decides).
set_source_files_properties(src/kernels_avx512.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx512vl;-mavx512dq;-mfma;-O3;-Wno-maybe-uninitialized")
# (GCC 12 warns falsely inside its own AVX-512 intrinsics headers.)
target_include_directories(interplay_predictor PUBLIC include PRIVATE src)
target_link_libraries(interplay_predictor PUBLIC interplay_sim PRIVATE ${TORCH_LIBRARIES} OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json interplay_warnings)
