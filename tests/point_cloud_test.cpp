#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "mapping/point_cloud.hpp"

namespace rescue {
namespace {

TEST(PointCloud, BackProjectsValidPixelsIntoTheWorld) {
  const CameraIntrinsics k = CameraIntrinsics::from_fov(64, 48, 58, 45);
  DepthImage depth(64, 48, 2.0f);
  depth.at(0, 0) = 0.0f;  // invalid
  LabelImage labels(64, 48, 7);
  // Camera 1 m above the origin looking along +x (optical z = world x).
  Transform T = Transform::Identity();
  T.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  T.translation() = Eigen::Vector3d(0, 0, 1);
  PointCloud cloud;
  depth_to_world_points(depth, k, T, 1, &labels, cloud);
  ASSERT_EQ(cloud.size(), 64u * 48u - 1u);
  for (size_t i = 0; i < cloud.size(); ++i) EXPECT_FLOAT_EQ(cloud.x_m[i], 2.0f);
  EXPECT_EQ(cloud.labels.front(), 7);
  // Pixel (1, 0) is left of centre and above it: world +y and +z.
  EXPECT_GT(cloud.y_m[0], 0.0f);
  EXPECT_GT(cloud.z_m[0], 1.0f);
  depth_to_world_points(depth, k, T, 4, nullptr, cloud);
  EXPECT_EQ(cloud.size(), 16u * 12u - 1u);
  EXPECT_TRUE(cloud.labels.empty());
}

TEST(PointCloud, WritesABinaryPly) {
  PointCloud cloud;
  cloud.x_m = {1, 2};
  cloud.y_m = {3, 4};
  cloud.z_m = {5, 6};
  cloud.labels = {10, 20};
  const auto path = std::filesystem::temp_directory_path() / "rescue_cloud_test.ply";
  write_ply(path, cloud);
  std::ifstream in(path, std::ios::binary);
  std::stringstream all;
  all << in.rdbuf();
  const std::string bytes = all.str();
  const size_t end = bytes.find("end_header\n");
  ASSERT_NE(end, std::string::npos);
  EXPECT_NE(bytes.find("element vertex 2"), std::string::npos);
  EXPECT_EQ(bytes.size(), end + 11 + 2 * 16);
  float x1 = 0;
  std::int32_t label1 = 0;
  std::memcpy(&x1, bytes.data() + end + 11 + 16, 4);
  std::memcpy(&label1, bytes.data() + end + 11 + 16 + 12, 4);
  EXPECT_EQ(x1, 2.0f);
  EXPECT_EQ(label1, 20);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace rescue
