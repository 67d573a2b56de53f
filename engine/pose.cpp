#include "engine/pose.hpp"

#include <cmath>

namespace rescue {

double wrap_angle_rad(double angle_rad) {
  double wrapped = std::remainder(angle_rad, 2.0 * kPi);
  if (wrapped <= -kPi) wrapped += 2.0 * kPi;
  return wrapped;
}

double yaw_of(const Transform& T_world_body) {
  const Eigen::Vector3d x_axis = T_world_body.linear().col(0);
  return std::atan2(x_axis.y(), x_axis.x());
}

Transform make_transform(const Eigen::Vector3d& translation_m, double roll_rad, double pitch_rad,
                         double yaw_rad) {
  Transform T = Transform::Identity();
  T.translation() = translation_m;
  T.linear() = (Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return T;
}

}  // namespace rescue
