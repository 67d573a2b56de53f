# perception: image-space scene understanding (label statistics and boxes now; the segmentation
# network and the victim detector from issues 4 and 6). Sees no Bullet or OpenGL type.
add_library(rescue_perception detection.cpp instance_boxes.cpp model_files.cpp seg_baseline.cpp
            seg_dataset.cpp victim_locator.cpp)
target_link_libraries(rescue_perception PUBLIC rescue_engine nlohmann_json::nlohmann_json
                      PRIVATE rescue_warnings)

# The segmentation network (libtorch): its own library, so that only this one file pays
# libtorch's compile cost (~25 s, ~1.3 GB) and its headers' warnings stay out of the rest.
find_package(Torch REQUIRED)
add_library(rescue_seg dgcnn.cpp segment_points.cpp victim_detector.cpp)
target_include_directories(rescue_seg SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
target_link_libraries(rescue_seg PUBLIC rescue_perception nlohmann_json::nlohmann_json
                      PRIVATE ${TORCH_LIBRARIES} rescue_warnings)
# clang 14 (the fuzz build, scripts/fuzz) cannot compile libtorch's headers as C++20 (an
# incomplete c10::IValue in a constexpr std::vector); these sources need no C++20.
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  # As source options: they come after the standard flag CMake adds (target options do not).
  set_source_files_properties(dgcnn.cpp segment_points.cpp victim_detector.cpp
                              PROPERTIES COMPILE_OPTIONS -std=c++17)
endif()
