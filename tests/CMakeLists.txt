find_package(GTest REQUIRED)
include(GoogleTest)

# One test program per unit, each run by ctest.
set(RESCUE_TESTS
  arena_file_test
  arena_gen_test
  dgcnn_test
  fixed_rate_loop_test
  instance_boxes_test
  mission_test
  metric_mapper_test
  occupancy_grid_test
  point_cloud_test
  read_file_test
  rgbd_camera_test
  robot_params_test
  robot_physics_test
  seg_dataset_test
  semantic_map_test
  topology_test
  explorer_test
  route_follower_test
  scenario_test
  module_timing_test
  detection_test
  victim_locator_test
  height_anchor_test
  wall_match_test
)
# Under the sanitizers everything runs about 6x slower, and each rescue command pays ASan's and
# libtorch's start-up: the ceilings are raised there (they catch hangs, not slowness).
set(RESCUE_TEST_TIMEOUT 600)
set(RESCUE_CLI_TIMEOUT 300)
if(RESCUE_SANITIZE)
  set(RESCUE_TEST_TIMEOUT 1200)
  set(RESCUE_CLI_TIMEOUT 900)
endif()
set(RESCUE_TEST_ENV "")
if(RESCUE_SANITIZE OR RESCUE_FUZZ)
  set(RESCUE_TEST_ENV "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
endif()
foreach(name ${RESCUE_TESTS})
  add_executable(${name} ${name}.cpp test_scenes.cpp)
  target_link_libraries(${name} PRIVATE rescue_app GTest::gtest_main rescue_warnings)
  target_compile_definitions(${name} PRIVATE RESCUE_TEST_ASSETS="${PROJECT_SOURCE_DIR}/assets")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT ${RESCUE_TEST_TIMEOUT} ENVIRONMENT "${RESCUE_TEST_ENV}")
endforeach()

# The command line: exit codes and messages for bad input, and that nothing is written (the
# shell tests below share its time ceiling).
add_test(NAME cli_test
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:rescue>
                 ${PROJECT_SOURCE_DIR}/assets)
set_tests_properties(cli_test PROPERTIES TIMEOUT ${RESCUE_CLI_TIMEOUT} ENVIRONMENT "${RESCUE_TEST_ENV}")

# The shipped small-arena scenarios, end to end through `rescue scenario`, one test each (so
# that ctest runs them side by side): their expectations, and their determinism hashes against
# tests/golden/scenarios.json (README "Determinism"). The large and generated arenas' scenarios
# run too long for the suite: their first 20 simulated seconds are checked against the golden
# file instead (their full runs: scripts/golden).
set(RESCUE_GOLDEN ${CMAKE_CURRENT_SOURCE_DIR}/golden/scenarios.json)
# Under the sanitizers (about 6x slower) each small scenario runs its first 40 s instead,
# against that run's golden hashes: the same check on a prefix, to keep CI's sanitizer suite
# within its time.
set(RESCUE_SCENARIO_CAP "")
if(RESCUE_SANITIZE)
  set(RESCUE_SCENARIO_CAP --max-sim-time 40 --hashes-only)
endif()
# Exploration (issue 9): the small arena explored, and two arenas it must refuse with a reason.
foreach(scenario assets/scenarios/small_6x4 assets/scenarios/small_noisy_sensing
                 assets/scenarios/fault_depth_noise_2x assets/scenarios/fault_dropped_frames
                 assets/scenarios/fault_odometry_drift assets/scenarios/fault_stuck_wheel
                 assets/scenarios/fault_victim_glimpse assets/scenarios/explore_small_6x4
                 assets/scenarios/explore_small_6x4_box
                 tests/exploration/explore_enclosed_start tests/exploration/explore_weak_motors)
  get_filename_component(name ${scenario} NAME)
  add_test(NAME scenario_${name}
           COMMAND $<TARGET_FILE:rescue> scenario ${PROJECT_SOURCE_DIR}/${scenario}.yaml
                   --golden ${RESCUE_GOLDEN} ${RESCUE_SCENARIO_CAP}
                   --out ${CMAKE_CURRENT_BINARY_DIR}/scenarios_out)
  set_tests_properties(scenario_${name} PROPERTIES TIMEOUT 900 ENVIRONMENT "${RESCUE_TEST_ENV}")
endforeach()
add_test(NAME scenarios_capped_golden
         COMMAND $<TARGET_FILE:rescue> scenario
                 ${PROJECT_SOURCE_DIR}/assets/scenarios/large_52x15.yaml
                 ${PROJECT_SOURCE_DIR}/assets/scenarios/generated_3004.yaml
                 --max-sim-time 20 --hashes-only --golden ${RESCUE_GOLDEN}
                 --out ${CMAKE_CURRENT_BINARY_DIR}/scenarios_capped_out)
set_tests_properties(scenarios_capped_golden PROPERTIES TIMEOUT 900 ENVIRONMENT "${RESCUE_TEST_ENV}")

# The optional window under a virtual X server (xvfb-run, from the package xvfb).
add_test(NAME window_test
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/window_test.sh $<TARGET_FILE:rescue>)
set_tests_properties(window_test PROPERTIES TIMEOUT ${RESCUE_CLI_TIMEOUT} ENVIRONMENT "${RESCUE_TEST_ENV}")

# SIGINT / SIGTERM midway: exit 128 + signal, finished files complete, the report says so.
add_test(NAME interrupt_test
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/interrupt_test.sh $<TARGET_FILE:rescue>)
set_tests_properties(interrupt_test PROPERTIES TIMEOUT ${RESCUE_CLI_TIMEOUT} ENVIRONMENT "${RESCUE_TEST_ENV}")

# Fuzz targets: replayed over their corpus and past crashes (README "Fuzzing").
add_subdirectory(fuzz)
