# engine: the clock, physics, off-screen rendering, plain data types, files and logging.
# Knows nothing of arenas, robots or maps.
add_library(rescue_engine
  atomic_file.cpp
  fixed_rate_loop.cpp
  interrupt.cpp
  labels.cpp
  log.cpp
  mesh.cpp
  module_timing.cpp
  offscreen_renderer.cpp
  physics_world.cpp
  pose.cpp
  read_file.cpp
  random.cpp
  worker_thread.cpp
  yaml_fields.cpp
)
target_include_directories(rescue_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_features(rescue_engine PUBLIC cxx_std_20)
# Eigen types (poses) and yaml-cpp nodes (the shared field readers) are in public headers.
target_link_libraries(rescue_engine
  PUBLIC Eigen3::Eigen PkgConfig::YAMLCPP Threads::Threads
  PRIVATE rescue_warnings PkgConfig::BULLET PkgConfig::OSMESA)
