# mapping: point clouds from depth images (and, from issue 3 on, the occupancy grid). Sees no
# Bullet or OpenGL type, so it can be fed recorded data.
add_library(rescue_mapping map_truth.cpp occupancy_grid.cpp point_cloud.cpp)
target_link_libraries(rescue_mapping PUBLIC rescue_engine PRIVATE rescue_warnings)
