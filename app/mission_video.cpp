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

// OpenCV's view of an image's pixels, no copy: Rgb8 is packed, so the rows are 8-bit r, g, b
// (colours given to OpenCV's drawing are in that order here).
cv::Mat rgb_mat(const ColorImage& image) {
  static_assert(sizeof(Rgb8) == 3, "Rgb8 must be packed for OpenCV to read it");
  return cv::Mat(image.height, image.width, CV_8UC3,
                 const_cast<Rgb8*>(image.pixels.data()));  // NOLINT: written only through `canvas`
}

const cv::Scalar kVictimColour(220, 30, 200), kRobotColour(0, 200, 255);

}  // namespace

struct MissionVideo::Impl {
  std::filesystem::path path, temporary;
  cv::VideoWriter writer;
  cv::Mat bgr;  // the frame in the writer's channel order, reused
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
  ColorImage view(2 * kPanelWidth, kPanelHeight);
  std::fill(view.pixels.begin(), view.pixels.end(), Rgb8{40, 40, 40});
  cv::Mat canvas = rgb_mat(view);
  // Left: the camera with the detector's boxes and scores.
  if (!camera.empty()) {
    cv::Mat left = canvas(cv::Rect(0, 0, kPanelWidth, kPanelHeight));
    cv::resize(rgb_mat(camera), left, left.size());
    const double sx = double(kPanelWidth) / camera.width, sy = double(kPanelHeight) / camera.height;
    for (const Detection& d : detections) {
      const cv::Rect box(int(d.box.x0 * sx), int(d.box.y0 * sy), int((d.box.x1 - d.box.x0) * sx),
                         int((d.box.y1 - d.box.y0) * sy));
      cv::rectangle(left, box, kVictimColour, 2);
      cv::putText(left, std::to_string(int(std::lround(100 * d.score))) + "%",
                  cv::Point(box.x, std::max(12, box.y - 4)), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                  kVictimColour, 1, cv::LINE_AA);
    }
  }
  // Right: the top-down metric map, scaled to fit, with the robot and the victims found.
  const GridSpec& spec = grid.spec();
  const ColorImage top = top_down_view(grid, 1);
  const double scale =
      std::min(double(kPanelWidth) / top.width, double(kPanelHeight - 40) / top.height);
  const cv::Size size(int(top.width * scale), int(top.height * scale));
  const int left = kPanelWidth + (kPanelWidth - size.width) / 2, top_row = 30;
  cv::Mat map = canvas(cv::Rect(left, top_row, size.width, size.height));
  cv::resize(rgb_mat(top), map, size, 0, 0, cv::INTER_NEAREST);
  const auto pixel = [&](double x_m, double y_m) {
    const double u = (x_m - spec.origin_m.x()) / spec.resolution_m * scale;
    const double v = (spec.dims.y() - (y_m - spec.origin_m.y()) / spec.resolution_m) * scale;
    return cv::Point(left + int(u), top_row + int(v));
  };
  for (const Eigen::Vector3d& p : found) {
    cv::circle(canvas, pixel(p.x(), p.y()), 6, kVictimColour, cv::FILLED, cv::LINE_AA);
  }
  const cv::Point at = pixel(robot.x_m, robot.y_m);
  const cv::Point ahead =
      pixel(robot.x_m + 0.5 * std::cos(robot.yaw_rad), robot.y_m + 0.5 * std::sin(robot.yaw_rad));
  cv::circle(canvas, at, 5, kRobotColour, cv::FILLED, cv::LINE_AA);
  cv::line(canvas, at, ahead, kRobotColour, 2, cv::LINE_AA);
  cv::putText(canvas, caption, cv::Point(kPanelWidth + 10, 20), cv::FONT_HERSHEY_SIMPLEX, 0.55,
              cv::Scalar(235, 235, 235), 1, cv::LINE_AA);
  return view;
}

void MissionVideo::add(const ColorImage& view) {
  cv::cvtColor(rgb_mat(view), impl_->bgr, cv::COLOR_RGB2BGR);  // the writer takes BGR
  impl_->writer.write(impl_->bgr);
  ++impl_->frames;
}

int MissionVideo::finish() {
  impl_->writer.release();
  std::filesystem::rename(impl_->temporary, impl_->path);
  impl_->finished = true;
  return impl_->frames;
}

}  // namespace rescue
