#include "app/image_files.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/atomic_file.hpp"
#include "engine/yaml_fields.hpp"

namespace rescue {

namespace {

void write_png(const std::filesystem::path& path, const cv::Mat& mat) {
  std::vector<unsigned char> bytes;
  if (!cv::imencode(".png", mat, bytes)) {
    throw std::runtime_error("cannot encode " + path.string() + " as PNG");
  }
  write_file_atomic(path, std::as_bytes(std::span(bytes.data(), bytes.size())));
}

}  // namespace

Rgb8 class_color(SemanticClass cls) {
  switch (cls) {
    case SemanticClass::floor:
      return {240, 220, 40};
    case SemanticClass::wall:
      return {220, 40, 40};
    case SemanticClass::inclined_ramp:
      return {40, 80, 230};
    case SemanticClass::flat_ramp:
      return {240, 120, 200};
    case SemanticClass::victim:
      return {40, 200, 60};
    case SemanticClass::robot:
      return {128, 128, 128};
    default:
      return {0, 0, 0};
  }
}

void write_color_png(const std::filesystem::path& path, const ColorImage& image) {
  cv::Mat mat(image.height, image.width, CV_8UC3);
  for (int v = 0; v < image.height; ++v) {
    auto* row = mat.ptr<cv::Vec3b>(v);
    for (int u = 0; u < image.width; ++u) {
      const Rgb8 p = image.at(u, v);
      row[u] = cv::Vec3b(p.b, p.g, p.r);
    }
  }
  write_png(path, mat);
}

void draw_labelled_box(ColorImage& image, int x0, int y0, int x1, int y1, Rgb8 color,
                       const std::string& label) {
  static_assert(sizeof(Rgb8) == 3, "Rgb8 must be packed for OpenCV to draw on it");
  cv::Mat mat(image.height, image.width, CV_8UC3, image.pixels.data());
  const cv::Scalar c(color.r, color.g, color.b);  // the image's own channel order
  cv::rectangle(mat, cv::Point(x0, y0), cv::Point(x1 - 1, y1 - 1), c, 2);
  if (!label.empty()) {
    cv::putText(mat, label, cv::Point(x0, std::max(12, y0 - 4)), cv::FONT_HERSHEY_SIMPLEX, 0.45, c,
                1, cv::LINE_AA);
  }
}

ColorImage read_color_png(const std::filesystem::path& path) {
  const cv::Mat mat = cv::imread(path.string(), cv::IMREAD_COLOR);
  if (mat.empty()) throw ConfigError(path.string() + ": cannot read it as a colour image");
  ColorImage image(mat.cols, mat.rows);
  for (int v = 0; v < image.height; ++v) {
    const auto* row = mat.ptr<cv::Vec3b>(v);
    for (int u = 0; u < image.width; ++u) image.at(u, v) = Rgb8{row[u][2], row[u][1], row[u][0]};
  }
  return image;
}

void write_depth_png(const std::filesystem::path& path, const DepthImage& depth) {
  cv::Mat mat(depth.height, depth.width, CV_16UC1);
  for (int v = 0; v < depth.height; ++v) {
    auto* row = mat.ptr<std::uint16_t>(v);
    for (int u = 0; u < depth.width; ++u) {
      const double mm = std::round(double(depth.at(u, v)) * 1000.0);
      row[u] = static_cast<std::uint16_t>(std::clamp(mm, 0.0, 65535.0));
    }
  }
  write_png(path, mat);
}

void write_depth_preview_png(const std::filesystem::path& path, const DepthImage& depth,
                             double min_m, double max_m) {
  cv::Mat gray(depth.height, depth.width, CV_8UC1);
  cv::Mat invalid(depth.height, depth.width, CV_8UC1);
  for (int v = 0; v < depth.height; ++v) {
    for (int u = 0; u < depth.width; ++u) {
      const double z = depth.at(u, v);
      const double t = std::clamp((z - min_m) / (max_m - min_m), 0.0, 1.0);
      gray.at<std::uint8_t>(v, u) = static_cast<std::uint8_t>(std::lround(255.0 * (1.0 - t)));
      invalid.at<std::uint8_t>(v, u) = z > 0 ? 0 : 255;
    }
  }
  cv::Mat colored;
  cv::applyColorMap(gray, colored, cv::COLORMAP_TURBO);
  colored.setTo(cv::Scalar(0, 0, 0), invalid);
  write_png(path, colored);
}

void write_class_png(const std::filesystem::path& path, const LabelImage& labels) {
  cv::Mat mat(labels.height, labels.width, CV_8UC3);
  for (int v = 0; v < labels.height; ++v) {
    auto* row = mat.ptr<cv::Vec3b>(v);
    for (int u = 0; u < labels.width; ++u) {
      const Rgb8 c = class_color(label_class(labels.at(u, v)));
      row[u] = cv::Vec3b(c.b, c.g, c.r);
    }
  }
  write_png(path, mat);
}

void write_instance_png(const std::filesystem::path& path, const LabelImage& labels) {
  cv::Mat mat(labels.height, labels.width, CV_16UC1);
  for (int v = 0; v < labels.height; ++v) {
    auto* row = mat.ptr<std::uint16_t>(v);
    for (int u = 0; u < labels.width; ++u) {
      row[u] = static_cast<std::uint16_t>(label_instance(labels.at(u, v)));
    }
  }
  write_png(path, mat);
}

}  // namespace rescue
