# perception: image-space scene understanding (label statistics and boxes now; the segmentation
# network and the victim detector from issues 4 and 6). Sees no Bullet or OpenGL type.
add_library(rescue_perception instance_boxes.cpp seg_dataset.cpp)
target_link_libraries(rescue_perception PUBLIC rescue_engine PRIVATE rescue_warnings)
