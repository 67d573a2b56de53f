#include "app/mission_video.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "mapping/map_truth.hpp"

namespace rescue {

namespace {

constexpr int kPanelWidth = 640, kPanelHeight = 480;

cv::Mat to_bgr(const ColorImage& image) {
  cv::Mat mat(image.height, image.width, CV_8UC3);
  for (int v = 0; v < image.height; ++v) {
    for (int u = 0; u < image.width; ++u) {
      const Rgb8 p = image.at(u, v);
      mat.at<cv::Vec3b>(v, u) = cv::Vec3b(p.b, p.g, p.r);
    }
  }
  return mat;
}

}  // namespace

struct MissionVideo::Impl {
  std::filesystem::path path, temporary;
  cv::VideoWriter writer;
  int frames = 0;
  bool finished = false;
};

MissionVideo::MissionVideo(const std::filesystem::path& path, double fps)
    : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  // OpenCV picks the container from the extension: keep .avi on the temporary name.
  impl_->temporary =
      path.parent_path() / (path.stem().string() + ".part" + path.extension().string());
  impl_->writer.open(impl_->temporary.string(), cv::CAP_OPENCV_MJPEG,
                     cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps,
                     cv::Size(2 * kPanelWidth, kPanelHeight));
  if (!impl_->writer.isOpened()) {
    throw std::runtime_error(impl_->temporary.string() + ": cannot write the video");
  }
}

MissionVideo::~MissionVideo() {
  if (impl_->finished) return;
  impl_->writer.release();
  std::error_code ignored;
  std::filesystem::remove(impl_->temporary, ignored);
}

ColorImage compose_mission_view(const ColorImage& camera, const std::vector<Detection>& detections,
                                const OccupancyGrid& grid, const Pose2& robot,
                                const std::vector<Eigen::Vector3d>& found,
                                const std::string& caption) {
  cv::Mat frame(kPanelHeight, 2 * kPanelWidth, CV_8UC3, cv::Scalar(40, 40, 40));
  // Left: the camera with the detector's boxes and scores.
  if (!camera.empty()) {
    cv::Mat view = to_bgr(camera);
    if (view.cols != kPanelWidth || view.rows != kPanelHeight) {
      cv::resize(view, view, cv::Size(kPanelWidth, kPanelHeight));
    }
    const double sx = double(kPanelWidth) / camera.width, sy = double(kPanelHeight) / camera.height;
    for (const Detection& d : detections) {
      const cv::Rect box(int(d.box.x0 * sx), int(d.box.y0 * sy), int((d.box.x1 - d.box.x0) * sx),
                         int((d.box.y1 - d.box.y0) * sy));
      cv::rectangle(view, box, cv::Scalar(200, 30, 220), 2);
      cv::putText(view, std::to_string(int(std::lround(100 * d.score))) + "%",
                  cv::Point(box.x, std::max(12, box.y - 4)), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                  cv::Scalar(200, 30, 220), 1, cv::LINE_AA);
    }
    view.copyTo(frame(cv::Rect(0, 0, kPanelWidth, kPanelHeight)));
  }
  // Right: the top-down metric map, scaled to fit, with the robot and the victims found.
  const GridSpec& spec = grid.spec();
  cv::Mat map = to_bgr(top_down_view(grid, 1));
  const double scale =
      std::min(double(kPanelWidth) / map.cols, double(kPanelHeight - 40) / map.rows);
  cv::resize(map, map, cv::Size(), scale, scale, cv::INTER_NEAREST);
  const int left = kPanelWidth + (kPanelWidth - map.cols) / 2, top = 30;
  map.copyTo(frame(cv::Rect(left, top, map.cols, map.rows)));
  const auto pixel = [&](double x_m, double y_m) {
    const double u = (x_m - spec.origin_m.x()) / spec.resolution_m * scale;
    const double v = (spec.dims.y() - (y_m - spec.origin_m.y()) / spec.resolution_m) * scale;
    return cv::Point(left + int(u), top + int(v));
  };
  for (const Eigen::Vector3d& p : found) {
    cv::circle(frame, pixel(p.x(), p.y()), 6, cv::Scalar(200, 30, 220), cv::FILLED, cv::LINE_AA);
  }
  const cv::Point at = pixel(robot.x_m, robot.y_m);
  const cv::Point ahead =
      pixel(robot.x_m + 0.5 * std::cos(robot.yaw_rad), robot.y_m + 0.5 * std::sin(robot.yaw_rad));
  cv::circle(frame, at, 5, cv::Scalar(255, 200, 0), cv::FILLED, cv::LINE_AA);
  cv::line(frame, at, ahead, cv::Scalar(255, 200, 0), 2, cv::LINE_AA);
  cv::putText(frame, caption, cv::Point(kPanelWidth + 10, 20), cv::FONT_HERSHEY_SIMPLEX, 0.55,
              cv::Scalar(235, 235, 235), 1, cv::LINE_AA);
  ColorImage view(frame.cols, frame.rows);
  for (int v = 0; v < frame.rows; ++v) {
    for (int u = 0; u < frame.cols; ++u) {
      const cv::Vec3b p = frame.at<cv::Vec3b>(v, u);
      view.at(u, v) = Rgb8{p[2], p[1], p[0]};
    }
  }
  return view;
}

void MissionVideo::add(const ColorImage& view) {
  impl_->writer.write(to_bgr(view));
  ++impl_->frames;
}

int MissionVideo::finish() {
  impl_->writer.release();
  std::filesystem::rename(impl_->temporary, impl_->path);
  impl_->finished = true;
  return impl_->frames;
}

}  // namespace rescue
