# app: wires the modules into runs (simulation, mission, frame dumps, benchmarks) and the
# `rescue` program. The only module that sees all the others.
# GLFW: the optional window (`rescue mission --window`).
find_package(glfw3 REQUIRED)
add_library(rescue_app
  bench.cpp
  det_commands.cpp
  det_dataset_cmd.cpp
  explorer.cpp
  frame_dump.cpp
  image_files.cpp
  map_bench.cpp
  metric_mapper.cpp
  mission.cpp
  mission_video.cpp
  mission_window.cpp
  navigator.cpp
  map_pictures.cpp
  octomap_export.cpp
  progress_line.cpp
  scenario.cpp
  seg_commands.cpp
  semantic_mapper.cpp
  seg_dataset_cmd.cpp
  simulation.cpp
  topology_cmd.cpp
  traversability_cmd.cpp
  topology_mapper.cpp
  truth_map.cpp
  victim_mapper.cpp
)
target_compile_definitions(rescue_app PRIVATE
  RESCUE_SOURCE_ASSETS="${PROJECT_SOURCE_DIR}/assets")
target_link_libraries(rescue_app
  PUBLIC rescue_world rescue_robot rescue_mapping rescue_perception rescue_seg
         nlohmann_json::nlohmann_json
  PRIVATE rescue_warnings rescue_opencv glfw ${OCTOMAP_LIBRARIES})
target_include_directories(rescue_app SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
# OctoMap prints debug lines from its headers unless NDEBUG (asserts stay on here) or this.
target_compile_definitions(rescue_app PRIVATE OCTOMAP_NODEBUGOUT)

# jemalloc, told (main.cpp's malloc_conf) to keep freed memory: with glibc's malloc libtorch
# returns large tensors to the kernel after every operation and runs 7-10x slower here.
find_library(JEMALLOC_LIBRARY jemalloc REQUIRED)
add_executable(rescue main.cpp)
target_link_libraries(rescue PRIVATE rescue_app CLI11::CLI11 rescue_warnings ${JEMALLOC_LIBRARY})
