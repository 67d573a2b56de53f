# robot: the P3-AT (bodies, motors, parameters), wheel odometry, the RGB-D camera model and the
# route follower.
add_library(rescue_robot
  p3at.cpp
  robot_params.cpp
  rgbd_camera.cpp
  route_follower.cpp
  wheel_odometry.cpp
)
target_link_libraries(rescue_robot PUBLIC rescue_engine PRIVATE rescue_warnings)
