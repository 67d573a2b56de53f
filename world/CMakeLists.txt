# world: the arena format, its loader and writer, and the compiled arena (ground-truth solids,
# render meshes, physics bodies, victims).
add_library(rescue_world
  arena.cpp
  arena_file.cpp
  arena_gen.cpp
  arena_model.cpp
  victim_figure.cpp
)
target_link_libraries(rescue_world PUBLIC rescue_engine PRIVATE rescue_warnings)
