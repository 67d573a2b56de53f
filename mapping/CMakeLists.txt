# mapping: point clouds from depth images (and, from issue 3 on, the occupancy grid). Sees no
# Bullet or OpenGL type, so it can be fed recorded data.
add_library(rescue_mapping depth_row.cpp frontiers.cpp height_anchor.cpp map_truth.cpp wall_match.cpp occupancy_grid.cpp point_cloud.cpp topology.cpp
            traversability.cpp)
# The vectorised and the reference row stage must round alike: no fused multiply-adds.
set_source_files_properties(depth_row.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
target_link_libraries(rescue_mapping PUBLIC rescue_engine rescue_perception PRIVATE rescue_warnings)
