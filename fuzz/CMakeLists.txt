# libFuzzer targets (clang only): scripts/fuzz builds them with -DINTERPLAY_FUZZ=ON.
foreach(target fuzz_scenario fuzz_config)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE interplay_planner interplay_sim)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
