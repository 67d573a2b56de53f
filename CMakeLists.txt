cmake_minimum_required(VERSION 3.25)
project(rescue_sim VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
# Asserts stay on in RelWithDebInfo (CMake's default flags add -DNDEBUG).
string(REPLACE "-DNDEBUG" "" CMAKE_CXX_FLAGS_RELWITHDEBINFO "${CMAKE_CXX_FLAGS_RELWITHDEBINFO}")

option(RESCUE_WERROR "Treat warnings as errors (on under CI)" OFF)
option(RESCUE_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
# clang only (scripts/fuzz): the fuzz targets with libFuzzer, everything with the sanitizers.
option(RESCUE_FUZZ "Build the fuzz targets with libFuzzer (clang)" OFF)

add_library(rescue_warnings INTERFACE)
target_compile_options(rescue_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                                 -Wno-sign-conversion)
if(RESCUE_WERROR)
  target_compile_options(rescue_warnings INTERFACE -Werror)
endif()
if(RESCUE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  # GCC's -Wmaybe-uninitialized misfires on instrumented code (libtorch's intrusive_ptr in
  # dgcnn.cpp under CI's -Werror); the plain build keeps the warning.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
  add_link_options(-fsanitize=address,undefined)
endif()
if(RESCUE_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
# Debian's BulletConfig.cmake has broken relative paths; pkg-config works (float build).
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet)
# Link libOSMesa alone: glvnd's libGL before it breaks the off-screen context.
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(YAMLCPP REQUIRED IMPORTED_TARGET yaml-cpp)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
# OctoMap: the peer the metric map is benchmarked against, and the .bt export.
find_package(octomap REQUIRED)

# Debian's OpenCV CMake config comes only with the full libopencv-dev; the project needs just
# core, imgproc, imgcodecs, objdetect (the HOG baseline) and videoio (the mission's video), so
# they are found directly.
find_path(OPENCV_INCLUDE_DIR opencv2/imgcodecs.hpp PATH_SUFFIXES opencv4 REQUIRED)
foreach(module core imgproc imgcodecs objdetect videoio)
  find_library(OPENCV_${module}_LIBRARY opencv_${module} REQUIRED)
  list(APPEND OPENCV_LIBRARIES ${OPENCV_${module}_LIBRARY})
endforeach()
add_library(rescue_opencv INTERFACE)
target_include_directories(rescue_opencv SYSTEM INTERFACE ${OPENCV_INCLUDE_DIR})
target_link_libraries(rescue_opencv INTERFACE ${OPENCV_LIBRARIES})

add_subdirectory(engine)
add_subdirectory(world)
add_subdirectory(robot)
add_subdirectory(mapping)
add_subdirectory(perception)
add_subdirectory(app)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
