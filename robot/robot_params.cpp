#include "robot/robot_params.hpp"

#include "engine/yaml_fields.hpp"

namespace rescue {

namespace {

void require_divides(FieldReader& r, const std::string& key, int rate_hz, int tick_hz) {
  if (tick_hz % rate_hz != 0) {
    r.fail(key, "expected a rate that divides the physics tick rate of " + std::to_string(tick_hz) +
                    " Hz, got " + std::to_string(rate_hz));
  }
}

RobotParams parse_node(const YAML::Node& root, const std::string& source) {
  RobotParams p;
  p.source = source;
  FieldReader top(root, source, "");
  const std::string format = top.string("format");
  if (format != "rescue-robot/1") top.fail("format", "expected 'rescue-robot/1'");
  p.name = top.string("name");

  FieldReader physics = top.map("physics");
  p.tick_hz = physics.positive_integer_or("tick_hz", 240);
  p.solver_iterations = physics.positive_integer_or("solver_iterations", 30);
  physics.finish();

  FieldReader chassis = top.map("chassis");
  p.chassis.size_m = chassis.vec3("size");
  if (!(p.chassis.size_m.minCoeff() > 0)) chassis.fail("size", "expected three positive lengths");
  p.chassis.mass_kg = chassis.positive("mass");
  p.chassis.clearance_m = chassis.non_negative_or("clearance", 0.08);
  chassis.finish();

  FieldReader wheels = top.map("wheels");
  p.wheels.radius_m = wheels.positive("radius");
  p.wheels.width_m = wheels.positive("width");
  p.wheels.mass_kg = wheels.positive("mass");
  p.wheels.track_m = wheels.positive("track");
  p.wheels.wheelbase_m = wheels.positive("wheelbase");
  p.wheels.friction = wheels.positive_or("friction", 1.0);
  p.wheels.max_torque_nm = wheels.positive("max_torque");
  p.wheels.max_acceleration_mps2 = wheels.positive_or("max_acceleration", 0.5);
  wheels.finish();
  if (p.wheels.track_m - p.wheels.width_m < p.chassis.size_m.y()) {
    top.fail("wheels",
             "the wheels overlap the chassis: track - width must exceed the chassis "
             "width");
  }

  FieldReader odometry = top.map("odometry");
  const std::string yaw_source = odometry.string_or("yaw_source", "gyro");
  if (yaw_source == "gyro") {
    p.odometry.yaw_source = YawSource::gyro;
  } else if (yaw_source == "wheels") {
    p.odometry.yaw_source = YawSource::wheels;
  } else {
    odometry.fail("yaw_source", "expected gyro or wheels, got '" + yaw_source + "'");
  }
  p.odometry.effective_track_m = odometry.positive("effective_track");
  p.odometry.linear_noise = odometry.non_negative_or("linear_noise", 0.0);
  p.odometry.angular_noise = odometry.non_negative_or("angular_noise", 0.0);
  p.odometry.gyro_noise_radps = odometry.non_negative_or("gyro_noise", 0.0);
  p.odometry.gyro_bias_radps = odometry.number_or("gyro_bias", 0.0);
  odometry.finish();

  FieldReader controller = top.map("controller");
  p.controller.rate_hz = controller.positive_integer_or("rate_hz", 30);
  require_divides(controller, "rate_hz", p.controller.rate_hz, p.tick_hz);
  p.controller.speed_mps = controller.positive("speed");
  p.controller.heading_gain = controller.positive("heading_gain");
  p.controller.max_turn_rate_radps = controller.positive("max_turn_rate");
  p.controller.min_turn_rate_radps = controller.non_negative_or("min_turn_rate", 0.15);
  p.controller.turn_in_place_above_deg = controller.positive("turn_in_place_above_deg");
  p.controller.waypoint_tolerance_m = controller.positive("waypoint_tolerance");
  controller.finish();

  FieldReader camera = top.map("camera");
  p.camera.rate_hz = camera.positive_integer_or("rate_hz", 30);
  require_divides(camera, "rate_hz", p.camera.rate_hz, p.tick_hz);
  p.camera.width = camera.positive_integer_or("width", 640);
  p.camera.height = camera.positive_integer_or("height", 480);
  p.camera.hfov_deg = camera.positive("hfov_deg");
  p.camera.vfov_deg = camera.positive("vfov_deg");
  if (p.camera.hfov_deg >= 170 || p.camera.vfov_deg >= 170) {
    camera.fail("hfov_deg", "expected fields of view below 170 deg");
  }
  p.camera.min_range_m = camera.positive("min_range");
  p.camera.max_range_m = camera.positive("max_range");
  if (p.camera.max_range_m <= p.camera.min_range_m) {
    camera.fail("max_range", "expected max_range above min_range");
  }
  FieldReader mount = camera.map("mount");
  const Eigen::Vector3d xyz = mount.vec3("xyz");
  const Eigen::Vector3d rpy = mount.vec3_or("rpy_deg", Eigen::Vector3d::Zero());
  mount.finish();
  p.camera.T_body_mount =
      make_transform(xyz, deg_to_rad(rpy.x()), deg_to_rad(rpy.y()), deg_to_rad(rpy.z()));
  FieldReader noise = camera.map("depth_noise");
  p.camera.noise.enabled = noise.boolean_or("enabled", true);
  p.camera.noise.a_m = noise.non_negative_or("a", 0.0012);
  p.camera.noise.b_per_m = noise.non_negative_or("b", 0.0019);
  p.camera.noise.c_m = noise.non_negative_or("c", 0.4);
  noise.finish();
  camera.finish();
  top.finish();
  return p;
}

}  // namespace

RobotParams load_robot_params(const std::filesystem::path& path) {
  return parse_node(load_yaml_file(path), path.string());
}

RobotParams parse_robot_params(const std::string& yaml_text, const std::string& source_name) {
  return parse_node(load_yaml_text(yaml_text, source_name), source_name);
}

}  // namespace rescue
