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
  rgbd_camera_test
  robot_params_test
  robot_physics_test
  seg_dataset_test
  semantic_map_test
  topology_test
  route_follower_test
  scenario_test
  module_timing_test
  detection_test
  victim_locator_test
)
set(RESCUE_TEST_ENV "")
if(RESCUE_SANITIZE)
  set(RESCUE_TEST_ENV "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
endif()
foreach(name ${RESCUE_TESTS})
  add_executable(${name} ${name}.cpp test_scenes.cpp)
  target_link_libraries(${name} PRIVATE rescue_app GTest::gtest_main rescue_warnings)
  target_compile_definitions(${name} PRIVATE RESCUE_TEST_ASSETS="${PROJECT_SOURCE_DIR}/assets")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 600 ENVIRONMENT "${RESCUE_TEST_ENV}")
endforeach()

# The command line: exit codes and messages for bad input, and that nothing is written.
add_test(NAME cli_test
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:rescue>
                 ${PROJECT_SOURCE_DIR}/assets)
set_tests_properties(cli_test PROPERTIES TIMEOUT 300 ENVIRONMENT "${RESCUE_TEST_ENV}")

# The shipped short scenarios, end to end through `rescue scenario` (about 40 s): the full
# mission on the small arena with the shipped sensing and with noisy sensing, and their
# expectations.
add_test(NAME scenarios_small
         COMMAND $<TARGET_FILE:rescue> scenario
                 ${PROJECT_SOURCE_DIR}/assets/scenarios/small_6x4.yaml
                 ${PROJECT_SOURCE_DIR}/assets/scenarios/small_noisy_sensing.yaml
                 --out ${CMAKE_CURRENT_BINARY_DIR}/scenarios_out)
set_tests_properties(scenarios_small PROPERTIES TIMEOUT 600 ENVIRONMENT "${RESCUE_TEST_ENV}")

# The optional window under a virtual X server (xvfb-run, from the package xvfb).
add_test(NAME window_test
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/window_test.sh $<TARGET_FILE:rescue>)
set_tests_properties(window_test PROPERTIES TIMEOUT 300 ENVIRONMENT "${RESCUE_TEST_ENV}")
