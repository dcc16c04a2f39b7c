# One doctest executable per module, each registered with CTest.
function(interplay_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE doctest::doctest interplay_warnings ${INTERPLAY_TEST_LIBS})
  target_compile_definitions(${name} PRIVATE
    INTERPLAY_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    INTERPLAY_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  add_test(NAME ${name} COMMAND ${name})
endfunction()

set(INTERPLAY_TEST_LIBS interplay_sim)
interplay_test(test_sim sim/main.cpp sim/test_config.cpp sim/test_sumo_import.cpp sim/test_polyline.cpp sim/test_lane_graph.cpp sim/test_scenario_errors.cpp
  sim/test_idm.cpp sim/test_junction.cpp sim/test_world.cpp sim/test_reactive.cpp)
# White-box: the lane-graph builder and the YAML reader are private to sim/.
target_include_directories(test_sim PRIVATE ${PROJECT_SOURCE_DIR}/sim/src)
set(INTERPLAY_TEST_LIBS interplay_planner interplay_predictor)
interplay_test(test_planner planner/main.cpp planner/test_planner.cpp)
target_include_directories(test_planner PRIVATE ${PROJECT_SOURCE_DIR}/sim/src)
# The weight-file and checkpoint-state readers (no LibTorch, so the sanitizer build runs them too).
set(INTERPLAY_TEST_LIBS interplay_learn nlohmann_json::nlohmann_json)
interplay_test(test_formats predictor/main.cpp predictor/test_weights_format.cpp learn/test_run_state.cpp)
if(INTERPLAY_NEURAL)
  set(INTERPLAY_TEST_LIBS interplay_neural)
  interplay_test(test_predictor predictor/main.cpp predictor/test_neural.cpp predictor/test_fused.cpp)
  # White-box tests of the fused kernels (private headers of predictor/).
  find_package(Torch REQUIRED)
  target_include_directories(test_predictor PRIVATE ${PROJECT_SOURCE_DIR}/predictor/src)
  target_link_libraries(test_predictor PRIVATE ${TORCH_LIBRARIES})
  set(INTERPLAY_TEST_LIBS interplay_neural)
  interplay_test(test_learn learn/main.cpp learn/test_learn.cpp learn/test_rl.cpp learn/test_driving.cpp learn/test_numerics.cpp)
  target_include_directories(test_learn PRIVATE ${PROJECT_SOURCE_DIR}/predictor/src)
  target_include_directories(test_learn PRIVATE ${PROJECT_SOURCE_DIR}/learn/src)
  target_link_libraries(test_learn PRIVATE ${TORCH_LIBRARIES})
  # The RL algorithms learning classic control (0.5 to 10 min each on one core): slow. One CTest test per
  # case, so that CTest -j2 can run them beside the sanitizer build. A case passes only if doctest
  # ran exactly it and it passed (a filter that matched nothing would exit 0).
  add_executable(test_rl_learning learn/main.cpp learn/test_rl_learning.cpp)
  target_link_libraries(test_rl_learning PRIVATE doctest::doctest interplay_warnings interplay_neural ${TORCH_LIBRARIES})
  foreach(case "sac:SAC *" "td3:TD3 *" "ppo_cartpole:PPO reaches*CartPole*" "ppo_pendulum:PPO improves on Pendulum")
    string(REPLACE ":" ";" parts "${case}")
    list(GET parts 0 name)
    list(GET parts 1 filter)
    add_test(NAME test_rl_learning_${name} COMMAND test_rl_learning "--test-case=${filter}")
    set_tests_properties(test_rl_learning_${name} PROPERTIES LABELS slow COST 600
      PASS_REGULAR_EXPRESSION "test cases: +1 \\| +1 passed \\| +0 failed")
  endforeach()
endif()
set(INTERPLAY_TEST_LIBS interplay_app)
interplay_test(test_app app/main.cpp app/test_render.cpp app/test_follow.cpp app/test_plot.cpp app/test_training_runs.cpp app/test_calibrate.cpp app/test_evaluate.cpp app/test_intervals.cpp)
target_link_libraries(test_app PRIVATE PkgConfig::CAIRO)  # reads the plots back
add_test(NAME cli_errors COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/cli_errors.sh $<TARGET_FILE:interplay>)
# The five scenarios beyond the paper's: validate, render, run (CVTR, rule-based, the shipped model),
# no traffic-vs-traffic collision over 1000 flow sets.
if(INTERPLAY_NEURAL)
  set(_neural ON)
else()
  set(_neural OFF)
endif()
# The sanitizer build (-O0) checks 50 flow sets per scenario; 1000 there would take half an hour.
if(INTERPLAY_SANITIZE)
  set(_flows 50)
else()
  set(_flows 1000)
endif()
add_test(NAME new_scenarios COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/scenarios.sh $<TARGET_FILE:interplay> ${_neural} ${_flows})
# The docs' generated tables (README.md, docs/results.md) equal the experiments' files.
add_test(NAME generated_docs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/splice_generated.sh)
add_test(NAME config_docs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/config_docs.sh $<TARGET_FILE:interplay>)
if(INTERPLAY_NEURAL)
  # The README's main command as the README writes it, with the shipped model: seed 0 reaches its
  # goal and the output is the README's (docs/results/main_command.md).
  add_test(NAME main_command COMMAND ${PROJECT_SOURCE_DIR}/scripts/main-command --check $<TARGET_FILE:interplay>)
  # An installed copy in a temporary prefix: run, bench, the CMake package (builds a consumer project).
  add_test(NAME install COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/install.sh ${CMAKE_BINARY_DIR})
  # interplay experiment end to end on a tiny configuration (train, train-rl, bench shards, merge,
  # tables, figures, resume, Slurm scripts).
  add_test(NAME experiment COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/experiment.sh $<TARGET_FILE:interplay>)
  # Diagnostics through the logger: levels, interplay.log in every kind of run folder (appended on
  # resume, errors in it), --json stdout valid at any level, no library prints.
  add_test(NAME logging COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/logging.sh $<TARGET_FILE:interplay>)
  # SIGKILL at pseudo-random moments and inside checkpoint writes: train and train-rl resume to the
  # uninterrupted run's files; a killed bench leaves nothing partial.
  # docs/tutorial.md's commands, in order, as written (it trains for 20 episodes).
  add_test(NAME tutorial COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/tutorial.sh $<TARGET_FILE:interplay>)
  add_test(NAME kill_resume COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/kill_resume.sh $<TARGET_FILE:interplay>)
  # The shipped models and policies give the README's Tables 1 and 2 exactly (benches of seeds 0-49),
  # on any x86-64 CPU (the one numerics).
  add_test(NAME shipped_tables COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/shipped_tables.sh $<TARGET_FILE:interplay>)
  set_tests_properties(shipped_tables PROPERTIES LABELS slow TIMEOUT 1800)
  # The same for the generalization table (the five new scenarios, configs/generalization.yaml).
  add_test(NAME generalization_table COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/generalization_table.sh $<TARGET_FILE:interplay>)
  set_tests_properties(generalization_table PROPERTIES LABELS slow TIMEOUT 2400)
  # One numerics end to end: a short bench gives the stored episodes.csv on every kernel set this CPU
  # runs and on 1 and 2 workers (the scalar set is most of its time).
  add_test(NAME numerics COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/numerics.sh $<TARGET_FILE:interplay>)
  set_tests_properties(numerics PROPERTIES LABELS slow TIMEOUT 1800 COST 500)
  # The HTML replay in headless Chromium (two predictors side by side: the neural one needs the
  # plugin), and --video through ffmpeg; skipped without Chromium.
  add_test(NAME replay_browser COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/replay.sh $<TARGET_FILE:interplay>)
  set_tests_properties(replay_browser PROPERTIES SKIP_RETURN_CODE 77)
  # The same through --slurm on a real one-node Slurm cluster (loopback, no systemd); equal tables.
  add_test(NAME experiment_slurm COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/slurm.sh $<TARGET_FILE:interplay>)
  set_tests_properties(experiment_slurm PROPERTIES SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
  # The simulator, planner, parsers and commands again under AddressSanitizer + UBSan, without
  # LibTorch (its own build in build-sanitize/, with the fuzzers: 7 min alone on 2 cores at -O0, 12 min in a fresh-clone .ci/run
  # beside the RL tests).
  # The highest COST, so CTest starts it first: with the fuzzers after it, it is the longest chain.
  add_test(NAME sanitizers COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/sanitize ${CMAKE_BINARY_DIR}/../build-sanitize)
  set_tests_properties(sanitizers PROPERTIES LABELS slow TIMEOUT 2400 COST 3000)
  # Bounded fuzzing of the loaders and readers (30 s each) in the sanitizer build, after it.
  add_test(NAME fuzz COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/fuzz 30 1 ${CMAKE_BINARY_DIR}/../build-sanitize)
  set_tests_properties(fuzz PROPERTIES LABELS slow TIMEOUT 1800 SKIP_RETURN_CODE 77 DEPENDS sanitizers COST 400)
endif()
# SUMO: the export's files, calibrate against the stored SUMO runs, and (where SUMO is installed) a real SUMO run.
add_test(NAME sumo_export COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/sumo.sh $<TARGET_FILE:interplay> export)
add_test(NAME calibrate_stored COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/sumo.sh $<TARGET_FILE:interplay> stored)
add_test(NAME sumo_run COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/sumo.sh $<TARGET_FILE:interplay> sumo)
set_tests_properties(sumo_run PROPERTIES SKIP_RETURN_CODE 77)
add_test(NAME sumo_import COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/sumo.sh $<TARGET_FILE:interplay> import)
set_tests_properties(sumo_import PROPERTIES SKIP_RETURN_CODE 77)
add_test(NAME sumo_follow COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/sumo.sh $<TARGET_FILE:interplay> follow)
set_tests_properties(sumo_follow PROPERTIES SKIP_RETURN_CODE 77)
add_test(NAME sumo_world COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/sumo.sh $<TARGET_FILE:interplay> world)
set_tests_properties(sumo_world PROPERTIES SKIP_RETURN_CODE 77)
